#include "report/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <tuple>

#include "common/error.h"
#include "report/tables.h"

namespace kpam2::experiment {
namespace {

using PairKey = std::tuple<std::string, std::string, int>;  // task, method, trial index

std::map<PairKey, const TrialRecord*> ByPairKey(const std::vector<TrialRecord>& records) {
  std::map<PairKey, const TrialRecord*> by_key;
  for (const TrialRecord& r : records) by_key[{r.task, r.method, r.trial}] = &r;
  return by_key;
}

std::string FormatP(double p) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", p);
  return text;
}

std::string Percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%+.0f", 100 * fraction);
  return std::string(text) == "-0" ? "0" : text;
}

std::string WilsonText(int failures, int trials) {
  const RateInterval w = CalcWilsonInterval(failures, trials);
  char text[48];
  std::snprintf(text, sizeof text, "%.0f–%.0f %%", 100 * w.lo, 100 * w.hi);
  return text;
}

std::string ReasonText(Failure f) { return f == Failure::kNone ? "success" : FailureDisplayName(f); }

std::string Verdict(const PairedCell& c) {
  if (c.p >= kCompareSignificance) return "no significant difference";
  return c.only_b > c.only_a ? "B fails less" : "B fails more";
}

}  // namespace

RateInterval CalcPairedDifferenceInterval(const PairedCell& c) {
  const int n = c.pairs();
  if (n == 0) return {0, 0};
  const double p1 = double(c.failures_a()) / n, p2 = double(c.failures_b()) / n;
  const RateInterval w1 = CalcWilsonInterval(c.failures_a(), n), w2 = CalcWilsonInterval(c.failures_b(), n);
  // The correlation of the two failure indicators over the pairs (0 when a margin is empty).
  const double f11 = c.both_fail, f10 = c.only_b, f01 = c.only_a, f00 = c.both_succeed;  // (A fails, B fails)
  const double margins = (f11 + f10) * (f01 + f00) * (f11 + f01) * (f10 + f00);
  const double phi = margins > 0 ? (f11 * f00 - f10 * f01) / std::sqrt(margins) : 0.0;
  const double d = p2 - p1;
  const double lo2 = p2 - w2.lo, hi1 = w1.hi - p1, hi2 = w2.hi - p2, lo1 = p1 - w1.lo;
  const double delta = std::sqrt(std::max(0.0, lo2 * lo2 - 2 * phi * lo2 * hi1 + hi1 * hi1));
  const double eps = std::sqrt(std::max(0.0, hi2 * hi2 - 2 * phi * hi2 * lo1 + lo1 * lo1));
  return {std::max(-1.0, d - delta), std::min(1.0, d + eps)};
}

PairedComparison ComparePairedRuns(const std::vector<TrialRecord>& a, const std::vector<TrialRecord>& b,
                                   const std::string& file_a, const std::string& file_b) {
  const auto in_a = ByPairKey(a);
  const auto in_b = ByPairKey(b);
  std::map<std::pair<std::string, std::string>, PairedCell> cells;  // by (task, method)
  PairedComparison result;
  for (const auto& [key, ra] : in_a) {
    PairedCell& c = cells[{ra->task, ra->method}];
    const auto it = in_b.find(key);
    if (it == in_b.end()) {
      ++c.unpaired_a;
      ++result.unpaired_a;
      continue;
    }
    const TrialRecord& rb = *it->second;
    if (ra->seed != rb.seed || ra->instance != rb.instance) {
      throw InputError(file_b, "trial " + rb.id,
                       "not the same draws as " + file_a + ": seed " + std::to_string(rb.seed) + ", instance " +
                           rb.instance + " here but seed " + std::to_string(ra->seed) + ", instance " + ra->instance +
                           " there (another scenario seed or instance list?); compare pairs runs of the same draws only");
    }
    c.both_succeed += ra->success && rb.success;
    c.only_a += ra->success && !rb.success;
    c.only_b += !ra->success && rb.success;
    c.both_fail += !ra->success && !rb.success;
    if (ra->success != rb.success) {
      c.discordant.push_back({ra->trial, ra->instance, ra->success ? Failure::kNone : ra->failure,
                              rb.success ? Failure::kNone : rb.failure});
    }
  }
  for (const auto& [key, rb] : in_b) {
    if (in_a.count(key)) continue;
    ++cells[{rb->task, rb->method}].unpaired_b;
    ++result.unpaired_b;
  }

  // The tables' canonical order of tasks and methods.
  std::vector<TrialRecord> both = a;
  both.insert(both.end(), b.begin(), b.end());
  const ResultTables order = CalcResultTables(both);
  for (const TableRow& row : order.tasks) {
    for (const std::string& m : order.methods) {
      const auto it = cells.find({row.task, m});
      if (it == cells.end() || it->second.pairs() == 0) continue;
      PairedCell c = it->second;
      c.task = row.task;
      c.method = m;
      c.p = McNemarExactP(c.only_a, c.only_b);
      std::sort(c.discordant.begin(), c.discordant.end(),
                [](const DiscordantPair& x, const DiscordantPair& y) { return x.trial < y.trial; });
      result.cells.push_back(c);
    }
  }
  if (result.cells.empty()) {
    throw InputError(file_b, "", "no trial pairs with one in " + file_a +
                                     " (trials pair by task, method and index: are these runs of the same scenario?)");
  }
  return result;
}

std::string FormatComparisonMarkdown(const PairedComparison& cmp, const std::string& label_a,
                                     const std::string& label_b) {
  std::string s = "## Paired comparison of two runs on the same draws (exact McNemar test)\n\n";
  s += "A: " + MarkdownEscape(label_a) + "  \nB: " + MarkdownEscape(label_b) + "\n\n";
  s += "Trials of the same task, method and index are paired; each pair has the same seed and instance "
       "(checked). p: exact two-sided McNemar test on the discordant pairs; verdict at p < " +
       FormatP(kCompareSignificance) + ".\n\n";
  s += "Wilson: each rate's 95 % Wilson score interval (they overlap or not); B − A: the difference of the failure "
       "rates in points, with its 95 % interval for paired data (Newcombe's method 10).\n\n";
  s += "| Task | Method | Pairs | Both succeed | Only A succeeds | Only B succeeds | Both fail | Failure rate A | "
       "Failure rate B | Wilson A | Wilson B | B − A (points) | p (two-sided) | Verdict |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PairedCell& c : cmp.cells) {
    s += "| " + MarkdownEscape(TaskDisplayName(c.task)) + " | " + MarkdownEscape(MethodDisplayName(c.method)) + " | " +
         std::to_string(c.pairs()) + " | " + std::to_string(c.both_succeed) + " | " + std::to_string(c.only_a) +
         " | " + std::to_string(c.only_b) + " | " + std::to_string(c.both_fail) + " | " +
         FormatCell(c.failures_a(), c.pairs()) + " | " + FormatCell(c.failures_b(), c.pairs()) + " | " +
         WilsonText(c.failures_a(), c.pairs()) + " | " + WilsonText(c.failures_b(), c.pairs()) + " | " +
         Percent(double(c.failures_b() - c.failures_a()) / c.pairs()) + " [" +
         Percent(CalcPairedDifferenceInterval(c).lo) + ", " + Percent(CalcPairedDifferenceInterval(c).hi) + "] | " +
         FormatP(c.p) + " | " + Verdict(c) + " |\n";
  }
  if (cmp.unpaired_a > 0 || cmp.unpaired_b > 0) {
    s += "\nNot paired (left out): " + std::to_string(cmp.unpaired_a) + " trials of A, " +
         std::to_string(cmp.unpaired_b) + " of B.\n";
  }
  for (const PairedCell& c : cmp.cells) {
    s += "\n### " + MarkdownEscape(TaskDisplayName(c.task)) + ", " + MarkdownEscape(MethodDisplayName(c.method)) +
         "\n\n";
    s += "| | B succeeds | B fails |\n|---|---|---|\n";
    s += "| A succeeds | " + std::to_string(c.both_succeed) + " | " + std::to_string(c.only_a) + " |\n";
    s += "| A fails | " + std::to_string(c.only_b) + " | " + std::to_string(c.both_fail) + " |\n\n";
    s += std::to_string(c.pairs()) + " pairs, " + std::to_string(c.only_a + c.only_b) +
         " discordant; failure rate A " + FormatCell(c.failures_a(), c.pairs()) + ", B " +
         FormatCell(c.failures_b(), c.pairs()) + "; p = " + FormatP(c.p) + " (" + Verdict(c) + ")";
    if (c.unpaired_a > 0 || c.unpaired_b > 0) {
      s += "; not paired: " + std::to_string(c.unpaired_a) + " of A, " + std::to_string(c.unpaired_b) + " of B";
    }
    s += ".\n";
    if (!c.discordant.empty()) {
      s += "\nThe pairs whose outcome differs:\n\n| Trial | Instance | A | B |\n|---|---|---|---|\n";
      for (const DiscordantPair& d : c.discordant) {
        s += "| " + MarkdownEscape(c.method) + "/" + std::to_string(d.trial) + " | " + MarkdownEscape(d.instance) +
             " | " + ReasonText(d.failure_a) + " | " + ReasonText(d.failure_b) + " |\n";
      }
      // By reason: what the trials that changed failed of, in the run where they failed.
      std::map<std::string, int> a_fails, b_fails;
      for (const DiscordantPair& d : c.discordant) {
        if (d.a_succeeded()) ++b_fails[ReasonText(d.failure_b)];
        else ++a_fails[ReasonText(d.failure_a)];
      }
      const auto list = [](const std::map<std::string, int>& m) {
        std::string t;
        for (const auto& [reason, k] : m) t += (t.empty() ? "" : ", ") + std::to_string(k) + " " + reason;
        return t.empty() ? std::string("none") : t;
      };
      s += "\nFailed only in A: " + list(a_fails) + ". Failed only in B: " + list(b_fails) + ".\n";
    }
  }
  return s;
}

}  // namespace kpam2::experiment
