// Replaying one recorded trial of a run (`kpam2 replay DIR TRIAL_ID`): the trial is run again
// from the run's resolved scenario (DIR/scenario.resolved.json) exactly as the runner ran it
// (run/job.h), this time with its renders and, if asked, its time series, and the new record is
// checked byte for byte against the one in DIR/trials.jsonl.
#pragma once

#include <string>
#include <vector>

#include "results/trial_record.h"
#include "run/job.h"

namespace kpam2::experiment {

struct ReplayOptions {
  std::string dir;          // a result directory (kpam2 run --out): scenario.resolved.json, trials.jsonl
  std::string trial_id;     // "<method>/<index>", e.g. "closed_loop/7"; must be in DIR/trials.jsonl
  std::string objects_dir;  // the object catalog, to load the resolved scenario (LoadScenario)
  RenderMode render = RenderMode::kVideo;
  double video_fps = 25;    // RenderMode::kVideo
  bool log = false;         // also the per-step time series (TrialLog)
  int log_every = 10;       // a log row every this many control steps
};

struct ReplayResult {
  // DIR/replay/<method>_<index>/: trial.jsonl (the new record's line), the renders
  // <method>_<index>_{first,contact,last}.png and .mp4, the log <method>_<index>.csv, objects/.
  std::string out_dir;
  std::vector<std::string> files;  // the renders and log written there, existing ones only
  TrialRecord record;              // the new record
  std::string stored_line;         // the trial's line in DIR/trials.jsonl
  std::string new_line;            // ToJsonLine(record)
  bool identical = false;          // new_line == stored_line, byte for byte
  // When not identical: the first key (in the stored line's order) whose value differs, with both
  // values ("sim_time_s: 20.0000 stored, 19.9990 now"), or where the bytes first differ.
  std::string first_difference;
  // What the caller should know: the resolved scenario's hash is not the recorded one, or another
  // kpam2 revision wrote DIR.
  std::vector<std::string> notes;
};

// Replays the trial. Throws InputError (nothing written) when DIR is not a result directory, its
// resolved scenario does not load, or the trial id is malformed, not of the scenario or not
// recorded in DIR/trials.jsonl.
ReplayResult ReplayTrial(const ReplayOptions& options);

// The first key of `stored` (a trials.jsonl line) whose value differs in `now`, as in
// ReplayResult::first_difference; "" when the lines are byte-identical.
std::string FirstDifference(const std::string& stored, const std::string& now);

}  // namespace kpam2::experiment
