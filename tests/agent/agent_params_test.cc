// The built-in agents' parameter tables cover their structs.
#include "agent/agent_params.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "agent/insertion_agent.h"
#include "agent/lego_agent.h"
#include "agent/open_loop_agent.h"
#include "agent/wiping_agent.h"

namespace kpam2 {
namespace {

// Every double of the struct is in its table once (a field added to a struct without its table
// entry changes the struct's size and fails here).
template <class P>
void ExpectTableCovers(std::size_t doubles_not_in_table, std::size_t other_bytes) {
  P p;
  const ParamFields f = Fields(p);
  std::set<std::string> names;
  for (const ParamField& x : f) {
    EXPECT_TRUE(names.insert(x.name).second) << "twice: " << x.name;
    const char* at = reinterpret_cast<const char*>(x.value);
    EXPECT_GE(at, reinterpret_cast<const char*>(&p));
    EXPECT_LT(at, reinterpret_cast<const char*>(&p) + sizeof(P)) << x.name;
  }
  EXPECT_EQ(sizeof(P), (f.size() + doubles_not_in_table) * sizeof(double) + other_bytes);
}

TEST(AgentParams, EachTableCoversItsStruct) {
  ExpectTableCovers<InsertionAgentParams>(0, 0);
  ExpectTableCovers<LegoAgentParams>(0, 0);
  ExpectTableCovers<OpenLoopAgentParams>(0, 0);
  // The wiping agent: three doubles set from the scenario by its task, and force_feedback (a bool,
  // padded to a double).
  ExpectTableCovers<WipingAgentParams>(3, sizeof(double));
}

TEST(AgentParams, WithParamsSetsTheNamedFieldsOnly) {
  const OpenLoopAgentParams p = WithParams(OpenLoopAgentParams{}, {{"stiff_trans", 800}, {"settle_s", 0.1}});
  EXPECT_EQ(p.stiff_trans, 800);
  EXPECT_EQ(p.settle_s, 0.1);
  EXPECT_EQ(p.stiff_rot, OpenLoopAgentParams{}.stiff_rot);
  const NamedParams v = ValuesOf(p);
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v.front().first, "align_time_s");
  EXPECT_THROW(WithParams(OpenLoopAgentParams{}, {{"stiffness", 1}}), std::invalid_argument);
}

}  // namespace
}  // namespace kpam2
