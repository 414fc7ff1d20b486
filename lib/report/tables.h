// The paper's result tables from trial records: Table I (rows = tasks, columns = methods, cells
// "#failure/#trial (rate %)") with a 95 % Wilson score interval per cell, the failure-reason
// breakdown per cell (as Table II's notes do), per-instance rows and the tuned-on / not-tuned-on
// split. Pure functions of the records; the writers give byte-identical files for the same input.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "results/trial_record.h"

namespace kpam2::experiment {

// Two-sided 95 % normal quantile used for the Wilson interval.
constexpr double kWilsonZ95 = 1.959963984540054;

// An interval of failure rates, as fractions in [0, 1].
struct RateInterval {
  double lo = 0;
  double hi = 0;
};

// Wilson score interval for `failures` out of `trials` (trials ≥ 1, 0 ≤ failures ≤ trials); z is
// the normal quantile (kWilsonZ95 for 95 %). Returns {0, 1} when trials is 0.
RateInterval CalcWilsonInterval(int failures, int trials, double z = kWilsonZ95);

// Counts of one table cell.
struct Tally {
  int trials = 0;
  int failures = 0;
  // Failures by reason. kNone never appears: a failed record without a reason counts in
  // `failures` only.
  std::map<Failure, int> reasons;
  // failures / trials (0 when there are no trials).
  double rate() const;
  RateInterval wilson() const { return CalcWilsonInterval(failures, trials); }
};

// One row: a task (Table I), a task × instance, or a task × tuned-on group; cells by method id.
struct TableRow {
  std::string task;       // task id (tasks/registry.h)
  std::string instance;   // instance name (per-instance rows only)
  bool tuned_on = false;  // per-instance and tuned-split rows
  std::map<std::string, Tally> cells;
};

struct ResultTables {
  std::vector<std::string> methods;   // the columns: method ids present, canonical order
  std::vector<TableRow> tasks;        // Table I rows, canonical task order
  std::vector<TableRow> instances;    // per task, instances in order of first appearance
  std::vector<TableRow> tuned_split;  // per task: tuned on (if any), then not tuned on (if any)
  int total_trials = 0;
};

// Groups the records. Tasks in the paper's order (wiping, peg_hole, lego_block,
// usb_port) then unknown ids alphabetically; methods closed_loop, open_loop, pose_6dof, then
// unknown ids alphabetically.
ResultTables CalcResultTables(const std::vector<TrialRecord>& records);

// Printed names: "Printed peg-hole", …; "Our method (closed loop)", …; unknown ids as they are.
std::string TaskDisplayName(const std::string& task);
std::string MethodDisplayName(const std::string& method);
// Human-readable failure reason for notes: "no overlap", "collision with fixture", ….
std::string FailureDisplayName(Failure failure);

// "12/45 (27%)": the rate rounded half up to a whole percent.
std::string FormatCell(int failures, int trials);
// Table II-style note: reasons by count, most frequent first, e.g. "7 jam; 3 no overlap" ("" if none).
std::string FormatReasons(const Tally& tally);

// Exact two-sided McNemar test on the discordant pairs of a paired comparison: b pairs where only
// the first succeeded, c where only the second did (b, c ≥ 0). p = P(min(b, c) or fewer of b + c
// fair coin flips land one way), doubled, at most 1; 1 when b + c = 0.
double McNemarExactP(int b, int c);

// `s` for a Markdown table cell: '|' and backslashes escaped.
std::string MarkdownEscape(const std::string& s);

// The tables as text. Markdown: Table I with intervals, the failure-reason breakdown, the
// per-instance table and the tuned-on split. CSV (task rows): task, method, failures, trials,
// rate, wilson_lo, wilson_hi, then one column per failure reason (rates as fractions). The
// per-instance CSV has task, instance, tuned_on before the same columns. LaTeX: a booktabs
// tabular like the paper's Table I.
std::string FormatTableMarkdown(const std::vector<TrialRecord>& records);
std::string FormatTableCsv(const std::vector<TrialRecord>& records);
std::string FormatInstanceTableCsv(const std::vector<TrialRecord>& records);
std::string FormatTableLatex(const std::vector<TrialRecord>& records);

// Writes dir/table.md, dir/table.csv, dir/table_instances.csv, dir/table.tex and
// dir/table_wrench_spread.csv (report/wrench_spread.h; creates dir).
// Throws std::runtime_error when a file cannot be written.
void WriteTables(const std::vector<TrialRecord>& records, const std::string& dir);

// Reads DIR/trials.jsonl of each directory, in order. Blank lines are skipped. Throws InputError
// naming the file and line for a missing file, a malformed line, a partial last line (no newline
// and not valid JSON: an interrupted write), or an id seen twice in one file.
std::vector<TrialRecord> ReadTrials(const std::vector<std::string>& dirs);

}  // namespace kpam2::experiment
