#include "report/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <utility>

#include "report/wrench_spread.h"
#include "scenario/json_fields.h"

#include "tasks/registry.h"

namespace kpam2::experiment {

std::string MarkdownEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|' || c == '\\') out += '\\';  // '_' stays: no intraword emphasis in GFM
    out += c;
  }
  return out;
}

double McNemarExactP(int b, int c) {
  const int n = b + c, k = std::min(b, c);
  if (n == 0) return 1.0;
  double p = 0, term = std::pow(0.5, n);  // C(n, 0) / 2^n
  for (int i = 0; i <= k; ++i) {
    p += term;
    term *= static_cast<double>(n - i) / (i + 1);
  }
  return std::min(1.0, 2 * p);
}

namespace {

using internal::FormatFixed;

struct IdName {
  const char* id;
  const char* name;
};
// The paper's Table I columns (its rows are the tasks': Task::table_row, Task::title).
constexpr IdName kMethods[] = {{"closed_loop", "Our method (closed loop)"},
                               {"open_loop", "Open-loop baseline"},
                               {"pose_6dof", "6-DOF pose baseline"}};
// Every failure reason, in enum order (the CSV's reason columns).
constexpr Failure kReasons[] = {Failure::kJam,         Failure::kNoOverlap, Failure::kCollisionWithFixture,
                                Failure::kForceLimit,  Failure::kTimeout,   Failure::kJointLimit,
                                Failure::kSimDiverged, Failure::kError,     Failure::kCrash,
                                Failure::kRegistrationFailed, Failure::kWrongWayRound,
                                Failure::kOffByStud, Failure::kNotSeated, Failure::kGraspFailed,
                                Failure::kObjectDropped, Failure::kIkFailed, Failure::kCollisionInTransit,
                                Failure::kCollisionWithTable, Failure::kNotAlignedWithEdge, Failure::kContactLost,
                                Failure::kAgentError};

// Canonical position: known ids by their table index, unknown ids after them (then by name).
template <size_t N>
std::pair<int, std::string> OrderKey(const IdName (&known)[N], const std::string& id) {
  for (size_t i = 0; i < N; ++i) {
    if (id == known[i].id) return {static_cast<int>(i), ""};
  }
  return {static_cast<int>(N), id};
}

template <size_t N>
std::string DisplayName(const IdName (&known)[N], const std::string& id) {
  for (const auto& k : known) {
    if (id == k.id) return k.name;
  }
  return id;
}

// Canonical position of a task: registered tasks by their Table I row, unknown ids after them.
std::pair<int, std::string> TaskOrderKey(const std::string& id) {
  const Task* t = FindTaskOrNull(id);
  if (t) return {t->table_row(), ""};
  return {1 << 20, id};
}

void Count(const TrialRecord& r, Tally* t) {
  ++t->trials;
  if (!r.success) {
    ++t->failures;
    if (r.failure != Failure::kNone) ++t->reasons[r.failure];
  }
}

std::string Percent(double fraction) { return FormatFixed(100.0 * fraction, 1); }

// "[16.0–41.0%]" for a cell with trials; "" otherwise.
std::string IntervalText(const Tally& t, const char* dash) {
  if (t.trials == 0) return "";
  const RateInterval w = t.wilson();
  return "[" + Percent(w.lo) + dash + Percent(w.hi) + "%]";
}

std::string LatexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

const Tally& CellOf(const TableRow& row, const std::string& method) {
  static const Tally kEmpty;
  const auto it = row.cells.find(method);
  return it == row.cells.end() ? kEmpty : it->second;
}

std::string CsvCounts(const Tally& t) {
  const RateInterval w = t.wilson();
  std::string s = std::to_string(t.failures) + "," + std::to_string(t.trials) + "," + FormatFixed(t.rate(), 6) + "," +
                  FormatFixed(w.lo, 6) + "," + FormatFixed(w.hi, 6);
  for (Failure f : kReasons) {
    const auto it = t.reasons.find(f);
    s += "," + std::to_string(it == t.reasons.end() ? 0 : it->second);
  }
  return s;
}

std::string CsvReasonHeader() {
  std::string s = "failures,trials,rate,wilson_lo,wilson_hi";
  for (Failure f : kReasons) s += "," + ToString(f);
  return s;
}

// A Markdown table header: the fixed leading columns, then one column per method.
std::string MarkdownHeader(const std::vector<std::string>& lead, const std::vector<std::string>& methods) {
  std::string head = "|", rule = "|";
  for (const auto& l : lead) {
    head += " " + l + " |";
    rule += "---|";
  }
  for (const auto& m : methods) {
    head += " " + MarkdownEscape(MethodDisplayName(m)) + " |";
    rule += "---|";
  }
  return head + "\n" + rule + "\n";
}

std::string MarkdownCells(const TableRow& row, const std::vector<std::string>& methods, bool with_interval) {
  std::string s;
  for (const auto& m : methods) {
    const Tally& t = CellOf(row, m);
    std::string cell = t.trials == 0 ? "—" : FormatCell(t.failures, t.trials);
    if (with_interval && t.trials > 0) cell += " " + IntervalText(t, "–");
    s += " " + cell + " |";
  }
  return s + "\n";
}

// Distinct instances of `task` in `tuned_on` group.
int CountInstances(const ResultTables& tables, const std::string& task, bool tuned_on) {
  int n = 0;
  for (const auto& row : tables.instances) n += row.task == task && row.tuned_on == tuned_on;
  return n;
}

}  // namespace

RateInterval CalcWilsonInterval(int failures, int trials, double z) {
  if (trials <= 0) return {0, 1};
  const double n = trials;
  const double p = static_cast<double>(failures) / n;
  const double z2 = z * z;
  const double denominator = 1 + z2 / n;
  const double centre = (p + z2 / (2 * n)) / denominator;
  const double half = z / denominator * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // At p = 0 or 1 the bound is exactly 0 or 1; avoid a rounding residue there.
  const double lo = failures == 0 ? 0.0 : std::max(0.0, centre - half);
  const double hi = failures == trials ? 1.0 : std::min(1.0, centre + half);
  return {lo, hi};
}

double Tally::rate() const { return trials == 0 ? 0.0 : static_cast<double>(failures) / trials; }

ResultTables CalcResultTables(const std::vector<TrialRecord>& records) {
  ResultTables t;
  std::set<std::string> tasks, methods;
  for (const auto& r : records) {
    tasks.insert(r.task);
    methods.insert(r.method);
  }
  std::vector<std::string> task_order(tasks.begin(), tasks.end());
  std::sort(task_order.begin(), task_order.end(),
            [](const std::string& a, const std::string& b) { return TaskOrderKey(a) < TaskOrderKey(b); });
  t.methods.assign(methods.begin(), methods.end());
  std::sort(t.methods.begin(), t.methods.end(),
            [](const std::string& a, const std::string& b) { return OrderKey(kMethods, a) < OrderKey(kMethods, b); });
  t.total_trials = static_cast<int>(records.size());

  for (const auto& task : task_order) {
    TableRow row{task, "", false, {}};
    std::vector<TableRow> instances;
    TableRow tuned{task, "", true, {}}, not_tuned{task, "", false, {}};
    for (const auto& r : records) {
      if (r.task != task) continue;
      Count(r, &row.cells[r.method]);
      Count(r, &(r.instance_tuned_on ? tuned : not_tuned).cells[r.method]);
      auto it = std::find_if(instances.begin(), instances.end(), [&](const TableRow& i) {
        return i.instance == r.instance && i.tuned_on == r.instance_tuned_on;
      });
      if (it == instances.end()) {
        instances.push_back(TableRow{task, r.instance, r.instance_tuned_on, {}});
        it = instances.end() - 1;
      }
      Count(r, &it->cells[r.method]);
    }
    t.tasks.push_back(std::move(row));
    for (auto& i : instances) t.instances.push_back(std::move(i));
    if (!tuned.cells.empty()) t.tuned_split.push_back(std::move(tuned));
    if (!not_tuned.cells.empty()) t.tuned_split.push_back(std::move(not_tuned));
  }
  return t;
}

std::string TaskDisplayName(const std::string& task) {
  const Task* t = FindTaskOrNull(task);
  return t ? t->title() : task;
}
std::string MethodDisplayName(const std::string& method) { return DisplayName(kMethods, method); }

std::string FailureDisplayName(Failure failure) {
  std::string s = ToString(failure);
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

std::string FormatCell(int failures, int trials) {
  if (trials <= 0) return std::to_string(failures) + "/" + std::to_string(trials);
  const long long percent = (200LL * failures + trials) / (2LL * trials);  // round half up, exactly
  return std::to_string(failures) + "/" + std::to_string(trials) + " (" + std::to_string(percent) + "%)";
}

std::string FormatReasons(const Tally& tally) {
  std::vector<std::pair<Failure, int>> reasons(tally.reasons.begin(), tally.reasons.end());
  // Most frequent first; ties in enum order (the map's order, kept by the stable sort).
  std::stable_sort(reasons.begin(), reasons.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string s;
  for (const auto& [failure, count] : reasons) {
    if (count == 0) continue;
    s += (s.empty() ? "" : "; ") + std::to_string(count) + " " + FailureDisplayName(failure);
  }
  return s;
}

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Per instance and method, the median error of the peg_end estimate the method acted on (trials
// without an estimate left out): where the pose baseline's template differs from the instance,
// its error grows; the keypoint detection's does not.
std::string EstimateErrorMarkdown(const std::vector<TrialRecord>& records, const ResultTables& t) {
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>> e;
  for (const TrialRecord& r : records) {
    if (std::isnan(r.estimate_error_m) || std::isnan(r.estimate_error_rad)) continue;
    auto& cell = e[{r.task, r.instance}][r.method];
    cell.first.push_back(r.estimate_error_m * 1e3);
    cell.second.push_back(r.estimate_error_rad * 180 / M_PI);
  }
  std::string s = "\n## Keypoint estimate error per instance\n\n";
  s += "Median error of the peg_end estimate each method acted on, against the truth (mm / deg).\n\n";
  s += MarkdownHeader({"Task", "Instance"}, t.methods);
  for (const auto& row : t.instances) {
    s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " | " + MarkdownEscape(row.instance) + " |";
    const auto it = e.find({row.task, row.instance});
    for (const auto& m : t.methods) {
      const auto c = it == e.end() ? decltype(it->second)::const_iterator() : it->second.find(m);
      if (it == e.end() || c == it->second.end() || c->second.first.empty()) {
        s += " — |";
        continue;
      }
      char buf[64];
      std::snprintf(buf, sizeof buf, " %.1f / %.1f |", Median(c->second.first), Median(c->second.second));
      s += buf;
    }
    s += "\n";
  }
  return s;
}

// Paired comparison of the closed loop against each baseline on the same draws (trial i of both
// methods shares its instance, grasp, placement and detection noise).
std::string PairedTestMarkdown(const std::vector<TrialRecord>& records, const ResultTables& t) {
  std::map<std::pair<std::string, std::string>, std::map<int, bool>> outcome;  // (task, method) → trial → success
  for (const TrialRecord& r : records) outcome[{r.task, r.method}][r.trial] = r.success;
  std::string s;
  for (const auto& row : t.tasks) {
    const auto ours = outcome.find({row.task, "closed_loop"});
    if (ours == outcome.end()) continue;
    for (const auto& m : t.methods) {
      if (m == "closed_loop") continue;
      const auto other = outcome.find({row.task, m});
      if (other == outcome.end()) continue;
      int pairs = 0, only_ours = 0, only_other = 0;  // successes of one method where the other failed
      for (const auto& [trial, ok] : ours->second) {
        const auto o = other->second.find(trial);
        if (o == other->second.end()) continue;
        ++pairs;
        only_ours += ok && !o->second;
        only_other += !ok && o->second;
      }
      if (pairs == 0) continue;
      if (s.empty()) {
        s = "\n## Paired comparison on the same draws (exact McNemar test)\n\n";
        s += "Trials of the same index share instance, grasp, placement and detection noise.\n\n";
        s += "| Task | Closed loop vs | Pairs | Only closed loop succeeded | Only the baseline succeeded | p (two-sided) |\n";
        s += "|---|---|---|---|---|---|\n";
      }
      char p[32];
      std::snprintf(p, sizeof p, "%.2g", McNemarExactP(only_ours, only_other));
      s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " | " + MarkdownEscape(MethodDisplayName(m)) + " | " +
           std::to_string(pairs) + " | " + std::to_string(only_ours) + " | " + std::to_string(only_other) + " | " + p +
           " |\n";
    }
  }
  return s;
}

}  // namespace

std::string FormatTableMarkdown(const std::vector<TrialRecord>& records) {
  const ResultTables t = CalcResultTables(records);
  std::string s = "## Table I: #failure/#trial (failure rate)\n\n";
  if (records.empty()) return s + "No trial records.\n";
  s += std::to_string(t.total_trials) + " trials. In brackets: the 95 % Wilson score interval of the failure rate.\n\n";
  s += MarkdownHeader({"Task"}, t.methods);
  for (const auto& row : t.tasks) {
    s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " |" + MarkdownCells(row, t.methods, true);
  }

  s += "\n## Failure reasons (as in Table II's notes)\n\n";
  s += "| Task | Method | Failure rate | Note on failure |\n|---|---|---|---|\n";
  for (const auto& row : t.tasks) {
    for (const auto& m : t.methods) {
      const Tally& cell = CellOf(row, m);
      if (cell.trials == 0) continue;
      s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " | " + MarkdownEscape(MethodDisplayName(m)) + " | " +
           FormatCell(cell.failures, cell.trials) + " | " + (cell.failures ? FormatReasons(cell) : "—") + " |\n";
    }
  }

  s += "\n## Per instance\n\n";
  s += MarkdownHeader({"Task", "Instance", "Tuned on"}, t.methods);
  for (const auto& row : t.instances) {
    s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " | " + MarkdownEscape(row.instance) + " | " +
         (row.tuned_on ? "yes" : "no") + " |" + MarkdownCells(row, t.methods, false);
  }

  s += "\n## Tuned on vs not tuned on\n\n";
  s += MarkdownHeader({"Task", "Instances"}, t.methods);
  for (const auto& row : t.tuned_split) {
    const int n = CountInstances(t, row.task, row.tuned_on);
    s += "| " + MarkdownEscape(TaskDisplayName(row.task)) + " | " + (row.tuned_on ? "tuned on" : "not tuned on") +
         " (" + std::to_string(n) + (n == 1 ? " instance" : " instances") + ") |" + MarkdownCells(row, t.methods, true);
  }
  s += PairedTestMarkdown(records, t);
  s += EstimateErrorMarkdown(records, t);
  s += FormatWrenchSpreadMarkdown(records);
  return s;
}

std::string FormatTableCsv(const std::vector<TrialRecord>& records) {
  const ResultTables t = CalcResultTables(records);
  std::string s = "task,method," + CsvReasonHeader() + "\n";
  for (const auto& row : t.tasks) {
    for (const auto& m : t.methods) {
      const Tally& cell = CellOf(row, m);
      if (cell.trials > 0) s += CsvField(row.task) + "," + CsvField(m) + "," + CsvCounts(cell) + "\n";
    }
  }
  return s;
}

std::string FormatInstanceTableCsv(const std::vector<TrialRecord>& records) {
  const ResultTables t = CalcResultTables(records);
  std::string s = "task,instance,tuned_on,method," + CsvReasonHeader() + "\n";
  for (const auto& row : t.instances) {
    for (const auto& m : t.methods) {
      const Tally& cell = CellOf(row, m);
      if (cell.trials == 0) continue;
      s += CsvField(row.task) + "," + CsvField(row.instance) + "," + (row.tuned_on ? "true" : "false") + "," +
           CsvField(m) + "," + CsvCounts(cell) + "\n";
    }
  }
  return s;
}

std::string FormatTableLatex(const std::vector<TrialRecord>& records) {
  const ResultTables t = CalcResultTables(records);
  std::string s = "% kpam2 Table I: #failure/#trial (failure rate); below each cell the 95 % Wilson score interval.\n";
  s += "% Needs \\usepackage{booktabs}.\n";
  s += "\\begin{tabular}{l" + std::string(t.methods.size(), 'c') + "}\n\\toprule\nTask";
  for (const auto& m : t.methods) s += " & " + LatexEscape(MethodDisplayName(m));
  s += " \\\\\n\\midrule\n";
  for (const auto& row : t.tasks) {
    std::string counts = LatexEscape(TaskDisplayName(row.task)), intervals;
    for (const auto& m : t.methods) {
      const Tally& cell = CellOf(row, m);
      counts += " & " + (cell.trials == 0 ? std::string("--") : LatexEscape(FormatCell(cell.failures, cell.trials)));
      intervals +=
          " & " + (cell.trials == 0 ? std::string() : "{\\footnotesize " + LatexEscape(IntervalText(cell, "--")) + "}");
    }
    s += counts + " \\\\\n" + intervals + " \\\\\n";
  }
  return s + "\\bottomrule\n\\end{tabular}\n";
}

void WriteTables(const std::vector<TrialRecord>& records, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::pair<const char*, std::string> files[] = {
      {"table.md", FormatTableMarkdown(records)},
      {"table.csv", FormatTableCsv(records)},
      {"table_instances.csv", FormatInstanceTableCsv(records)},
      {"table.tex", FormatTableLatex(records)},
      {"table_wrench_spread.csv", FormatWrenchSpreadCsv(records)},
  };
  for (const auto& [name, text] : files) {
    const std::string path = (fs::path(dir) / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path);
  }
}

}  // namespace kpam2::experiment
