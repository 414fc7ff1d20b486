// The runner's test-only fault injection (KPAM2_INJECT_FAULT): what it accepts and what it refuses.
#include "run/runner.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace kpam2::experiment {
namespace {

TEST(InjectedFaults, ParsesTrialIdsAndKinds) {
  EXPECT_TRUE(ParseInjectedFaults(nullptr).empty());
  EXPECT_TRUE(ParseInjectedFaults("").empty());
  const auto faults = ParseInjectedFaults("closed_loop/3:segv,open_loop/0:throw,closed_loop/12:abort,x/1:kill");
  ASSERT_EQ(faults.size(), 4u);
  EXPECT_EQ(faults.at("closed_loop/3"), InjectedFault::kSegv);
  EXPECT_EQ(faults.at("open_loop/0"), InjectedFault::kThrow);
  EXPECT_EQ(faults.at("closed_loop/12"), InjectedFault::kAbort);
  EXPECT_EQ(faults.at("x/1"), InjectedFault::kKill);
}

TEST(InjectedFaults, MalformedValuesNameTheVariable) {
  for (const char* value : {"closed_loop/3", "closed_loop/3:melt", ":segv", "closed_loop/3:segv,", "a:segv,,b:abort"}) {
    try {
      ParseInjectedFaults(value);
      ADD_FAILURE() << "accepted: " << value;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "KPAM2_INJECT_FAULT") << e.what();
      EXPECT_NE(std::string(e.what()).find("segv, abort, kill, throw"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace kpam2::experiment
