// Paired comparison of two runs of the same draws (`kpam2 compare A B`): the same scenario run
// with another agent, gain or setting. Trials are paired by (task, method, trial index); a pair
// must share its derived seed and instance (the same draws), otherwise the runs are refused. Per
// task and method: the 2×2 table of paired outcomes, both failure rates with their Wilson
// intervals, the difference with its paired interval, the exact two-sided McNemar p on the
// discordant pairs and those pairs with each run's failure reason. Pure functions of the records.
#pragma once

#include <string>
#include <vector>

#include "report/tables.h"
#include "results/trial_record.h"

namespace kpam2::experiment {

// Below this p a difference is reported as one (FormatComparisonMarkdown's verdict column).
constexpr double kCompareSignificance = 0.05;

// A pair whose outcomes differ: the trial, its instance and each run's failure (kNone where it
// succeeded).
struct DiscordantPair {
  int trial = 0;
  std::string instance;
  Failure failure_a = Failure::kNone;
  Failure failure_b = Failure::kNone;
  bool a_succeeded() const { return failure_a == Failure::kNone; }
};

// The paired outcomes of one task and method. "only_a": A succeeded where B failed.
struct PairedCell {
  std::string task;    // task id (tasks/registry.h)
  std::string method;  // method id
  int both_succeed = 0;
  int only_a = 0;
  int only_b = 0;
  int both_fail = 0;
  int unpaired_a = 0;  // trials of this task and method in A whose index B lacks
  int unpaired_b = 0;  // and the other way round
  double p = 1;        // McNemarExactP(only_a, only_b)
  std::vector<DiscordantPair> discordant;  // by trial index
  int pairs() const { return both_succeed + only_a + only_b + both_fail; }
  int failures_a() const { return only_b + both_fail; }  // of the paired trials
  int failures_b() const { return only_a + both_fail; }
};

// The 95 % interval of the paired difference of failure rates, B's minus A's (Newcombe 1998,
// "Improved confidence intervals for the difference between binomial proportions based on paired
// data", method 10: both rates' Wilson intervals combined with the pairs' correlation), as
// fractions in [-1, 1]; {0, 0} without pairs.
RateInterval CalcPairedDifferenceInterval(const PairedCell& cell);

struct PairedComparison {
  // Tasks and methods present in both runs, in the tables' canonical order (CalcResultTables);
  // only cells with at least one pair.
  std::vector<PairedCell> cells;
  int unpaired_a = 0;  // trials of A without a partner in B (other task, method or index)
  int unpaired_b = 0;
};

// Pairs the records of run A (`a`, read from `file_a`) with those of run B. Throws InputError
// naming file_b when a pair has another seed or instance in B than in A (not the same draws: e.g.
// another scenario seed), and when no trial pairs at all.
PairedComparison ComparePairedRuns(const std::vector<TrialRecord>& a, const std::vector<TrialRecord>& b,
                                   const std::string& file_a, const std::string& file_b);

// The comparison as Markdown: a summary table (one row per task and method), then each cell's 2×2
// table with its failure rates and p. `label_a`, `label_b` name the runs (their directories).
std::string FormatComparisonMarkdown(const PairedComparison& comparison, const std::string& label_a,
                                     const std::string& label_b);

}  // namespace kpam2::experiment
