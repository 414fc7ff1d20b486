// `kpam2 run`, `kpam2 validate`, `kpam2 table`: scenarios in, trial records and tables out.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "common/error.h"
#include "experiment/runner.h"
#include "experiment/scenario.h"
#include "experiment/tables.h"

namespace kpam2::cli {
namespace {
std::string ObjectsDir() { return std::string(KPAM2_SOURCE_DIR) + "/objects"; }
}  // namespace

int RunValidate(const std::string& scenario_path) {
  const experiment::Scenario s = experiment::LoadScenario(scenario_path, ObjectsDir());
  int trials = 0;
  for (const auto& m : s.methods) trials += m.trials;
  std::printf("%s: valid — task %s, %zu instances, %zu methods, %d trials, hash %s\n", scenario_path.c_str(),
              s.task.c_str(), s.instances.size(), s.methods.size(), trials, experiment::ScenarioHash(s).c_str());
  return 0;
}

int RunRun(const RunOptions& o) {
  // Everything about the input is checked before anything is written.
  const experiment::Scenario s = experiment::LoadScenario(o.scenario, ObjectsDir());
  std::string out = o.out_dir.empty() ? "results/" + s.name : o.out_dir;
  experiment::RunOptions ro;
  ro.out_dir = out;
  ro.progress = !o.quiet;
  ro.threads = o.threads;
  const auto records = experiment::RunScenario(s, ro);
  std::printf("%s", experiment::FormatTableMarkdown(records).c_str());
  std::printf("\nresults: %s/ (trials.jsonl, table.md, table.csv, table.tex, renders/)\n", out.c_str());
  return 0;
}

int RunTable(const std::vector<std::string>& dirs) {
  const auto records = experiment::ReadTrials(dirs);
  std::printf("%s", experiment::FormatTableMarkdown(records).c_str());
  return 0;
}

}  // namespace kpam2::cli
