// The trial runner: expands a scenario into trials (instance × grasp perturbation × placement ×
// detection noise, one draw per trial index), runs every method on the identical draws, and writes
// the results. The runner knows methods only by name through MakeAgent; it never branches on one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "experiment/scenario.h"
#include "experiment/trial_record.h"

namespace kpam2::experiment {

// The agent a method name stands for. Throws InputError for an unknown name.
std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& scenario);

struct RunOptions {
  std::string out_dir;        // created; holds trials.jsonl, timing.jsonl, tables, renders, objects
  bool progress = true;       // a line per trial on stderr
  int threads = 1;            // trials in parallel, one Bullet world each; results identical to 1
};

// Runs the scenario. Writes out_dir/scenario.resolved.json first, then appends each finished
// trial to out_dir/trials.jsonl (whole lines, flushed), wall-clock times to timing.jsonl, and at
// the end the tables (table.md/.csv/.tex) and renders (renders/*.png). Returns the records in
// trial order (method by method).
std::vector<TrialRecord> RunScenario(const Scenario& scenario, const RunOptions& options);

}  // namespace kpam2::experiment
