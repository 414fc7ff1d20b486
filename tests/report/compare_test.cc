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
  EXPECT_NE(md.find("| Printed peg-hole | Our method (closed loop) | 5 | 1 | 2 | 1 | 1 | 2/5 (40%) | 3/5 (60%) | "),
            std::string::npos)
      << md;
  // The discordant pairs, each with both outcomes, and the tally by reason.
  ASSERT_EQ(cell.discordant.size(), 3u);
  EXPECT_EQ(cell.discordant[0].trial, 1);
  EXPECT_TRUE(cell.discordant[0].a_succeeded());
  EXPECT_EQ(cell.discordant[2].trial, 3);
  EXPECT_EQ(cell.discordant[2].failure_a, Failure::kJam);
  EXPECT_EQ(cell.discordant[2].failure_b, Failure::kNone);
  EXPECT_NE(md.find("| closed_loop/1 | peg_b | success | " + FailureDisplayName(Failure::kJam) + " |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("Failed only in A: 1 " + FailureDisplayName(Failure::kJam) + ". Failed only in B: 2 " +
                    FailureDisplayName(Failure::kJam) + "."),
            std::string::npos)
      << md;
}

PairedCell Cell(int both_succeed, int only_a, int only_b, int both_fail) {
  PairedCell c;
  c.both_succeed = both_succeed;
  c.only_a = only_a;
  c.only_b = only_b;
  c.both_fail = both_fail;
  return c;
}

// The paired difference's interval (B's failure rate minus A's): it holds the estimate, stays in
// [-1, 1], turns over when A and B swap, and is narrower for pairs that agree (positively
// correlated outcomes, the same draws) than the same rates would give independent samples.
TEST(Compare, PairedDifferenceIntervalHoldsTheEstimateAndNarrowsWithAgreement) {
  for (const PairedCell& c : {Cell(12, 11, 1, 6), Cell(0, 0, 5, 15), Cell(20, 0, 0, 0), Cell(3, 9, 0, 8)}) {
    const RateInterval d = CalcPairedDifferenceInterval(c);
    const double estimate = double(c.failures_b() - c.failures_a()) / c.pairs();
    EXPECT_LE(d.lo, estimate);
    EXPECT_GE(d.hi, estimate);
    EXPECT_GE(d.lo, -1.0);
    EXPECT_LE(d.hi, 1.0);
    const RateInterval swapped = CalcPairedDifferenceInterval(Cell(c.both_succeed, c.only_b, c.only_a, c.both_fail));
    EXPECT_NEAR(swapped.lo, -d.hi, 1e-12);
    EXPECT_NEAR(swapped.hi, -d.lo, 1e-12);
  }
  // 18 of 45 fail in both runs, the same trials: no difference, and a tight interval about 0;
  // the same rates without the agreement (7 fail in both, 11 in each alone) give a wider one.
  const RateInterval agree = CalcPairedDifferenceInterval(Cell(27, 0, 0, 18));
  const RateInterval apart = CalcPairedDifferenceInterval(Cell(16, 11, 11, 7));
  EXPECT_LT(agree.lo, 0);
  EXPECT_GT(agree.hi, 0);
  EXPECT_LT(agree.hi - agree.lo, apart.hi - apart.lo);
  // Eleven trials fail only in B, one only in A, of 30 (McNemar p 0.0063): the interval
  // excludes 0.
  EXPECT_GT(CalcPairedDifferenceInterval(Cell(12, 11, 1, 6)).lo, 0);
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
