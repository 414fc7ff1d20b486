#include "report/tables.h"

#include <limits>

#include <gtest/gtest.h>

#include "common/error.h"
#include "scenario/scenario_fixtures.h"

namespace kpam2::experiment {
namespace {

TrialRecord Record(const std::string& task, const std::string& method, int trial, const std::string& instance,
                   bool tuned_on, Failure failure) {
  TrialRecord r;
  r.trial = trial;
  r.id = method + "/" + std::to_string(trial);
  r.task = task;
  r.method = method;
  r.instance = instance;
  r.instance_tuned_on = tuned_on;
  r.seed = 1000 + trial;
  r.success = failure == Failure::kNone;
  r.failure = failure;
  return r;
}

// `n` trials of `method` on `task` alternating between two instances (a tuned on, b not), the
// first failures.size() of them failing with those reasons.
void AddTrials(std::vector<TrialRecord>* records, const std::string& task, const std::string& method, int n,
               const std::vector<Failure>& failures) {
  for (int i = 0; i < n; ++i) {
    const bool a = i % 2 == 0;
    const Failure f = i < static_cast<int>(failures.size()) ? failures[i] : Failure::kNone;
    records->push_back(Record(task, method, i, a ? "peg_a" : "peg_b", a, f));
  }
}

std::vector<Failure> Repeat(std::vector<std::pair<Failure, int>> counts) {
  std::vector<Failure> out;
  for (const auto& [f, n] : counts) out.insert(out.end(), n, f);
  return out;
}

// Table I's peg-hole row (12/45 closed loop, 19/20 open loop) plus a second, unknown task.
std::vector<TrialRecord> PaperLikeRecords() {
  std::vector<TrialRecord> records;
  // Listed before peg_hole on purpose: the table orders tasks itself.
  AddTrials(&records, "my_task", "open_loop", 4, {Failure::kTimeout});
  AddTrials(&records, "peg_hole", "open_loop", 20,
            Repeat({{Failure::kNoOverlap, 11}, {Failure::kJam, 6}, {Failure::kCollisionWithFixture, 2}}));
  AddTrials(&records, "peg_hole", "closed_loop", 45,
            Repeat({{Failure::kNoOverlap, 3}, {Failure::kJam, 7}, {Failure::kCollisionWithFixture, 2}}));
  return records;
}

TEST(Wilson, MatchesHandComputedValues) {
  // p̂ = 12/45, z = 1.95996: centre (p̂ + z²/2n)/(1 + z²/n) = 0.285019, half-width 0.125370.
  RateInterval w = CalcWilsonInterval(12, 45);
  EXPECT_NEAR(w.lo, 0.159649, 1e-6);
  EXPECT_NEAR(w.hi, 0.410388, 1e-6);
  // 0/20: [0, (z²/n)/(1 + z²/n)] = [0, 0.161125]; 20/20 mirrors it.
  w = CalcWilsonInterval(0, 20);
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_NEAR(w.hi, 0.161125, 1e-6);
  w = CalcWilsonInterval(20, 20);
  EXPECT_NEAR(w.lo, 0.838875, 1e-6);
  EXPECT_EQ(w.hi, 1.0);
  w = CalcWilsonInterval(19, 20);
  EXPECT_NEAR(w.lo, 0.763869, 1e-6);
  EXPECT_NEAR(w.hi, 0.991119, 1e-6);
  w = CalcWilsonInterval(0, 0);
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_EQ(w.hi, 1.0);
}

TEST(Tables, CellFormatRoundsHalfUp) {
  EXPECT_EQ(FormatCell(12, 45), "12/45 (27%)");
  EXPECT_EQ(FormatCell(19, 20), "19/20 (95%)");
  EXPECT_EQ(FormatCell(0, 20), "0/20 (0%)");
  EXPECT_EQ(FormatCell(20, 20), "20/20 (100%)");
  EXPECT_EQ(FormatCell(1, 8), "1/8 (13%)");   // 12.5 %
  EXPECT_EQ(FormatCell(1, 40), "1/40 (3%)");  // 2.5 %
}

TEST(Tables, GroupsRowsColumnsAndReasons) {
  const ResultTables t = CalcResultTables(PaperLikeRecords());
  EXPECT_EQ(t.total_trials, 69);
  ASSERT_EQ(t.methods, (std::vector<std::string>{"closed_loop", "open_loop"}));
  ASSERT_EQ(t.tasks.size(), 2u);
  EXPECT_EQ(t.tasks[0].task, "peg_hole");  // known tasks first, in the paper's order
  EXPECT_EQ(t.tasks[1].task, "my_task");
  const Tally& ours = t.tasks[0].cells.at("closed_loop");
  EXPECT_EQ(ours.failures, 12);
  EXPECT_EQ(ours.trials, 45);
  EXPECT_EQ(ours.reasons.at(Failure::kJam), 7);
  EXPECT_EQ(FormatReasons(ours), "7 jam; 3 no overlap; 2 collision with fixture");
  EXPECT_EQ(FormatReasons(t.tasks[0].cells.at("open_loop")), "11 no overlap; 6 jam; 2 collision with fixture");
  EXPECT_EQ(t.tasks[1].cells.count("closed_loop"), 0u);
  // Per instance: peg_a (tuned on) has the even trials.
  ASSERT_EQ(t.instances.size(), 4u);  // my_task × 2 comes after peg_hole × 2
  EXPECT_EQ(t.instances[0].task, "peg_hole");
  EXPECT_EQ(t.instances[0].instance, "peg_a");
  EXPECT_TRUE(t.instances[0].tuned_on);
  EXPECT_EQ(t.instances[0].cells.at("closed_loop").trials, 23);
  EXPECT_EQ(t.instances[0].cells.at("closed_loop").failures, 6);
  ASSERT_EQ(t.tuned_split.size(), 4u);
  EXPECT_TRUE(t.tuned_split[0].tuned_on);
  EXPECT_EQ(t.tuned_split[0].cells.at("open_loop").trials, 10);
  EXPECT_FALSE(t.tuned_split[1].tuned_on);
  EXPECT_EQ(t.tuned_split[1].cells.at("closed_loop").trials, 22);
}

TEST(Tables, DisplayNames) {
  EXPECT_EQ(TaskDisplayName("peg_hole"), "Printed peg-hole");
  EXPECT_EQ(TaskDisplayName("usb_port"), "USB port");
  EXPECT_EQ(TaskDisplayName("my_task"), "my_task");
  EXPECT_EQ(MethodDisplayName("closed_loop"), "Our method (closed loop)");
  EXPECT_EQ(MethodDisplayName("open_loop"), "Open-loop baseline");
  EXPECT_EQ(MethodDisplayName("pose_6dof"), "6-DOF pose baseline");
  EXPECT_EQ(FailureDisplayName(Failure::kForceLimit), "force limit");
}

TEST(Tables, MarkdownHasTableOneBreakdownAndInstances) {
  const std::string md = FormatTableMarkdown(PaperLikeRecords());
  EXPECT_NE(md.find("| Task | Our method (closed loop) | Open-loop baseline |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Printed peg-hole | 12/45 (27%) [16.0–41.0%] | 19/20 (95%) [76.4–99.1%] |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| my_task | — | 1/4 (25%)"), std::string::npos) << md;
  EXPECT_NE(md.find("| Printed peg-hole | Our method (closed loop) | 12/45 (27%) | 7 jam; 3 no overlap; 2 collision "
                    "with fixture |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Printed peg-hole | peg_a | yes | 6/23 (26%) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Printed peg-hole | tuned on (1 instance) |"), std::string::npos) << md;
  EXPECT_NE(FormatTableMarkdown({}).find("No trial records."), std::string::npos);
}

TEST(Tables, CsvIsMachineReadable) {
  const std::string csv = FormatTableCsv(PaperLikeRecords());
  EXPECT_EQ(csv,
            "task,method,failures,trials,rate,wilson_lo,wilson_hi,jam,no_overlap,collision_with_fixture,"
            "force_limit,timeout,joint_limit,sim_diverged,error,crash,registration_failed,wrong_way_round,off_by_stud,not_seated,grasp_failed,object_dropped,ik_failed,collision_in_transit,collision_with_table,not_aligned_with_edge,contact_lost,agent_error\n"
            "peg_hole,closed_loop,12,45,0.266667,0.159649,0.410388,7,3,2,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n"
            "peg_hole,open_loop,19,20,0.950000,0.763869,0.991119,6,11,2,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n"
            "my_task,open_loop,1,4,0.250000,0.045587,0.699358,0,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const std::string instances = FormatInstanceTableCsv(PaperLikeRecords());
  EXPECT_EQ(instances.substr(0, instances.find('\n')),
            "task,instance,tuned_on,method,failures,trials,rate,wilson_lo,wilson_hi,jam,no_overlap,"
            "collision_with_fixture,force_limit,timeout,joint_limit,sim_diverged,error,crash,registration_failed,wrong_way_round,off_by_stud,not_seated,grasp_failed,object_dropped,ik_failed,collision_in_transit,collision_with_table,not_aligned_with_edge,contact_lost,agent_error");
  EXPECT_NE(instances.find("\npeg_hole,peg_a,true,closed_loop,6,23,"), std::string::npos) << instances;
}

TEST(Tables, LatexIsABooktabsTabular) {
  const std::string tex = FormatTableLatex(PaperLikeRecords());
  EXPECT_NE(tex.find("\\begin{tabular}{lcc}\n\\toprule\nTask & Our method (closed loop) & Open-loop baseline \\\\\n"
                     "\\midrule\n"),
            std::string::npos)
      << tex;
  EXPECT_NE(tex.find("Printed peg-hole & 12/45 (27\\%) & 19/20 (95\\%) \\\\\n"
                     " & {\\footnotesize [16.0--41.0\\%]} & {\\footnotesize [76.4--99.1\\%]} \\\\\n"),
            std::string::npos)
      << tex;
  EXPECT_NE(tex.find("my\\_task & -- & 1/4 (25\\%)"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\bottomrule\n\\end{tabular}\n"), std::string::npos) << tex;
}

class TablesFiles : public testing::TempDirTest {};

TEST_F(TablesFiles, WritesDeterministicFiles) {
  const auto records = PaperLikeRecords();
  WriteTables(records, Path("out/a"));
  WriteTables(records, Path("out/b"));
  for (const char* name : {"table.md", "table.csv", "table_instances.csv", "table.tex", "table_wrench_spread.csv"}) {
    const std::string a = Read(std::string("out/a/") + name);
    EXPECT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, Read(std::string("out/b/") + name)) << name;
  }
  EXPECT_EQ(Read("out/a/table.md"), FormatTableMarkdown(records));
}

std::string Lines(const std::vector<TrialRecord>& records) {
  std::string s;
  for (const auto& r : records) s += ToJsonLine(r) + "\n";
  return s;
}

TEST_F(TablesFiles, ReadTrialsReadsDirectoriesInOrder) {
  auto records = PaperLikeRecords();
  const std::vector<TrialRecord> first(records.begin(), records.begin() + 4);
  const std::vector<TrialRecord> second(records.begin() + 4, records.end());
  Write("run1/trials.jsonl", Lines(first));
  Write("run2/trials.jsonl", Lines(second) + "\n");  // a blank line at the end is fine
  const auto read = ReadTrials({Path("run1"), Path("run2")});
  ASSERT_EQ(read.size(), records.size());
  for (size_t i = 0; i < read.size(); ++i) EXPECT_EQ(ToJsonLine(read[i]), ToJsonLine(records[i]));
  EXPECT_EQ(FormatTableCsv(read), FormatTableCsv(records));
  // A complete last line without its newline is accepted.
  Write("run3/trials.jsonl", ToJsonLine(records[0]));
  EXPECT_EQ(ReadTrials({Path("run3")}).size(), 1u);
}

void ExpectReadError(const std::string& dir, const std::string& file, const std::string& where,
                     const std::string& fragment) {
  try {
    ReadTrials({dir});
    FAIL() << "accepted " << dir;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(TablesFiles, ReadTrialsErrorsNameFileAndLine) {
  const auto records = PaperLikeRecords();
  const std::string good = ToJsonLine(records[0]) + "\n" + ToJsonLine(records[1]) + "\n";
  ExpectReadError(Path("missing"), Path("missing/trials.jsonl"), "", "cannot open");
  Write("malformed/trials.jsonl", good + "{\"id\": 3,\n");
  ExpectReadError(Path("malformed"), Path("malformed/trials.jsonl"), "line 3", "malformed trial record");
  Write("partial/trials.jsonl", good + ToJsonLine(records[2]).substr(0, 40));
  ExpectReadError(Path("partial"), Path("partial/trials.jsonl"), "line 3", "partial last line");
  Write("duplicate/trials.jsonl", good + ToJsonLine(records[0]) + "\n");
  ExpectReadError(Path("duplicate"), Path("duplicate/trials.jsonl"), "line 3", "duplicate trial id");
}

// A trial whose process crashed (kpam2 run --isolate) counts as a failure and is listed as one.
TEST(Tables, CrashedTrialsAreFailuresWithTheirReason) {
  std::vector<TrialRecord> records;
  AddTrials(&records, "peg_hole", "closed_loop", 4, {Failure::kCrash, Failure::kError, Failure::kCrash});
  const std::string csv = FormatTableCsv(records);
  EXPECT_NE(csv.find("\npeg_hole,closed_loop,3,4,0.750000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",2,0,0,0,0,0,0,0,0,0,0,0,0\n"), std::string::npos) << csv;  // the crash column, then twelve more reasons
  const std::string md = FormatTableMarkdown(records);
  EXPECT_NE(md.find("| 3/4 (75%) | 2 crash; 1 error |"), std::string::npos) << md;
}

}  // namespace
}  // namespace kpam2::experiment

namespace kpam2::experiment {
namespace {

// The estimate-error section: medians per instance and method; trials without an estimate
// (NaN, e.g. a failed registration) are left out, a method without any reads "—".
TEST(Tables, EstimateErrorSectionHasMediansPerInstanceAndMethod) {
  std::vector<TrialRecord> records;
  AddTrials(&records, "peg_hole", "closed_loop", 4, {});
  AddTrials(&records, "peg_hole", "pose_6dof", 4, {Failure::kRegistrationFailed});
  const double mm[] = {0.001, 0.003, 0.002, 0.004};
  for (size_t i = 0; i < records.size(); ++i) {
    records[i].estimate_error_m = records[i].method == "closed_loop" ? mm[i % 4] : 10 * mm[i % 4];
    records[i].estimate_error_rad = 0.01;
  }
  records[4].estimate_error_m = records[4].estimate_error_rad = std::numeric_limits<double>::quiet_NaN();
  const std::string md = FormatTableMarkdown(records);
  // peg_a: trials 0 and 2 (1 and 2 mm; pose: trial 2 only, 20 mm); peg_b: trials 1 and 3.
  EXPECT_NE(md.find("| Printed peg-hole | peg_a | 1.5 / 0.6 | 20.0 / 0.6 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Printed peg-hole | peg_b | 3.5 / 0.6 | 35.0 / 0.6 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace kpam2::experiment

namespace kpam2::experiment {
namespace {

// The paired test counts discordant pairs by trial index and gives the exact McNemar p-value:
// 10 pairs where only the closed loop succeeded and none the other way: p = 2 / 2^10.
TEST(Tables, PairedTestUsesTheSameDrawsAndTheExactMcNemarPValue) {
  std::vector<TrialRecord> records;
  AddTrials(&records, "peg_hole", "closed_loop", 12, {Failure::kJam});  // trial 0 fails
  AddTrials(&records, "peg_hole", "open_loop", 11, Repeat({{Failure::kJam, 11}}));  // all fail
  const std::string md = FormatTableMarkdown(records);
  // Pairs: trials 0..10; only closed loop succeeded in 1..10 (10), never the other way.
  EXPECT_NE(md.find("| Printed peg-hole | Open-loop baseline | 11 | 10 | 0 | 0.002 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace kpam2::experiment
