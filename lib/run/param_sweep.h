// Parameter sweeps (`kpam2 sweep`): one scenario with some of its values varied along JSON
// pointers — a grid over the varied keys, or the keys zipped — where each point is an ordinary run
// directory, DIR/points/<point>/, holding its own scenario (scenario.json, then the run's
// scenario.resolved.json, trials.jsonl, tables). So everything a run does (threads, --isolate,
// --resume after an interruption or kill -9, --shard and `kpam2 merge`) a sweep does point by
// point. The summary over the points (sweep.csv, sweep.md) is in sweep_summary.h.
#pragma once

#include <string>
#include <vector>

#include "run/merge.h"
#include "run/runner.h"
#include "run/sweep_summary.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {

// Parses "POINTER=V1,V2,…" (a comma inside brackets, braces or a quoted string does not split).
// The pointer must start with '/' (RFC 6901). Throws InputError naming `option` when malformed.
SweepAxis ParseSweepAxis(const std::string& text, const std::string& option = "--vary");

struct SweepSpec {
  std::string scenario_path;     // the base scenario file
  std::vector<SweepAxis> axes;   // at least one
  SweepMode mode = SweepMode::kGrid;
  std::string methods;           // non-empty: only these methods (comma-separated; KeepMethods)
};

// One point of a sweep.
struct SweepPoint {
  std::string name;                 // its directory under DIR/points: "<k>_<key>=<value>[_<key>=<value>…]"
  std::vector<std::string> values;  // one per axis, as given
  std::string scenario_text;        // DIR/points/<name>/scenario.json
  Scenario scenario;                // loaded from that text
};

struct SweepPlan {
  SweepSpec spec;
  Scenario base;
  std::vector<SweepPoint> points;  // grid: the first axis varies slowest; zip: value i of every axis
};

// Loads and checks the base scenario, then builds every point: the base's resolved scenario
// (ResolvedScenarioJson: every default filled in, paths absolute, ranges [lo, hi]) with the value
// of each axis put at its pointer — which must exist there — or, for "xF", the value there scaled
// (a number, both ends of a range, every number inside an object; an integer stays an integer
// when the product is whole). Each point's scenario is loaded as LoadScenario loads a file, named
// out_dir/points/<name>/scenario.json in its errors. Every bad point is reported (one InputError
// naming each point, its values and the file and pointer of each bad field) before anything is
// written; this function writes nothing. At most 10000 points.
SweepPlan PlanSweep(const SweepSpec& spec, const std::string& objects_dir, const std::string& out_dir);

struct SweepResult {
  int points = 0;               // points of the sweep
  int points_done = 0;          // of them, run to the end (of this shard)
  bool interrupted = false;     // stopped (RunOptions::stop) before every point was done
  std::string summary_markdown;  // sweep.md, when every point is done
};

// Runs `plan` into options.out_dir (DIR). First checks DIR: one holding a run (trials.jsonl) is
// refused; one holding a sweep (sweep.json) is refused unless options.existing says to resume it
// (the same points, each with the same scenario hash, and the same shard; else refused) or to
// overwrite it (its points' directories are deleted). Then writes every point's scenario.json and
// DIR/sweep.json, and runs the points in order, each with RunScenario and `options` (threads,
// isolate, shard, render, stop …) into DIR/points/<name>; when resuming, a point with results
// resumes and the others start. When every point is done, writes DIR/sweep.csv and DIR/sweep.md
// (of the shard's trials for a shard). Stops after the point in which options.stop was raised
// (RunResult::interrupted). Throws InputError for a refused DIR (nothing written then).
SweepResult RunSweep(const SweepPlan& plan, const RunOptions& options);

// DIR holds a sweep (DIR/sweep.json).
bool IsSweepDir(const std::string& dir);

struct SweepMergeResult {
  int points = 0;
  int trials = 0;    // merged, over all points
  int expected = 0;  // trials of the sweep, over all points
  std::string summary_markdown;
};

// Merges sweep directories — the shards of one sweep (kpam2 sweep … --shard I/N) — point by point
// with MergeResultDirs into options.out_dir, which then equals the directory of the whole sweep
// run at once: every point's directory, sweep.json (without the shard), sweep.csv and sweep.md.
// Throws InputError, before anything is written, when the directories are not sweeps of the same
// points or when any point's merge would be refused (see MergeResultDirs).
SweepMergeResult MergeSweepDirs(const MergeOptions& options);

}  // namespace kpam2::experiment
