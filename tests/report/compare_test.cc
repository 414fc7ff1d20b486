#include "report/compare.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "report/tables.h"

namespace kpam2::experiment {
namespace {

TrialRecord Record(const std::string& method, int trial, bool success, std::uint64_t seed = 0) {
  TrialRecord r;
  r.trial = trial;
  r.id = method + "/" + std::to_string(trial);
  r.task = "peg_hole";
  r.method = method;
  r.instance = trial % 2 ? "peg_b" : "peg_a";
  r.seed = seed ? seed : 1000 + trial;
  r.success = success;
  r.failure = success ? Failure::kNone : Failure::kJam;
  return r;
}

// Exact two-sided McNemar p: twice the binomial(n, ½) tail at min(b, c), at most 1.
TEST(Compare, McNemarExactPIsTheDoubledBinomialTail) {
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(3, 0), 0.25);            // 2 · 1/8
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 5), 0.0625);          // 2 · 1/32
  EXPECT_DOUBLE_EQ(McNemarExactP(1, 9), 2 * 11.0 / 1024);  // 2 · (1 + 10)/2^10
  EXPECT_DOUBLE_EQ(McNemarExactP(4, 4), 1.0);
}

// Pairs by (task, method, index): the four cells of the 2×2 table, both failure rates, unpaired
// trials counted apart.
TEST(Compare, CountsThePairedOutcomesPerMethod) {
  std::vector<TrialRecord> a, b;
  const bool a_ok[] = {true, true, true, false, false, true};
  const bool b_ok[] = {true, false, false, true, false, true};
  for (int i = 0; i < 6; ++i) a.push_back(Record("closed_loop", i, a_ok[i]));
  for (int i = 0; i < 5; ++i) b.push_back(Record("closed_loop", i, b_ok[i]));  // trial 5 only in A
  b.push_back(Record("open_loop", 0, false));                                 // a method only in B
  const PairedComparison c = ComparePairedRuns(a, b, "a/trials.jsonl", "b/trials.jsonl");
  ASSERT_EQ(c.cells.size(), 1u);
  const PairedCell& cell = c.cells[0];
  EXPECT_EQ(cell.method, "closed_loop");
  EXPECT_EQ(cell.both_succeed, 1);
  EXPECT_EQ(cell.only_a, 2);
  EXPECT_EQ(cell.only_b, 1);
  EXPECT_EQ(cell.both_fail, 1);
  EXPECT_EQ(cell.pairs(), 5);
  EXPECT_EQ(cell.failures_a(), 2);
  EXPECT_EQ(cell.failures_b(), 3);
  EXPECT_EQ(cell.unpaired_a, 1);
  EXPECT_DOUBLE_EQ(cell.p, 1.0);
  EXPECT_EQ(c.unpaired_a, 1);
  EXPECT_EQ(c.unpaired_b, 1);
  const std::string md = FormatComparisonMarkdown(c, "a", "b");
  EXPECT_NE(md.find("| Printed peg-hole | Our method (closed loop) | 5 | 1 | 2 | 1 | 1 | 2/5 (40%) | 3/5 (60%) | 1 |"),
            std::string::npos)
      << md;
}

// Another seed for a pair: not the same draws, refused with the file and the trial.
TEST(Compare, RefusesRunsOfOtherDraws) {
  const std::vector<TrialRecord> a = {Record("closed_loop", 0, true)};
  const std::vector<TrialRecord> b = {Record("closed_loop", 0, true, 77)};
  try {
    ComparePairedRuns(a, b, "a/trials.jsonl", "b/trials.jsonl");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "b/trials.jsonl");
    EXPECT_NE(std::string(e.what()).find("closed_loop/0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not the same draws"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ComparePairedRuns(a, {Record("open_loop", 0, true)}, "a", "b"), InputError);  // nothing pairs
}

}  // namespace
}  // namespace kpam2::experiment
