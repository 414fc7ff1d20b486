// Progress of a sweep on stderr. On a terminal: one self-updating line with a bar, trials
// done/total, failures so far, elapsed time and ETA. Elsewhere (CI, Slurm logs): plain lines, at
// most one per interval and only when a trial finished since the last, plus a final summary.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

#include "results/trial_record.h"

namespace kpam2::experiment {

struct ProgressOptions {
  bool enabled = true;      // false: print nothing
  bool terminal = false;    // the self-updating line (else plain lines)
  double interval_s = 10;   // plain lines: at most one per interval
};

// Thread-safe.
class SweepProgress {
 public:
  // `total` trials in the sweep, of which `already_done` (with `already_failed` failures) were
  // finished before this process started (resumed runs).
  SweepProgress(int total, int already_done, int already_failed, const ProgressOptions& options,
                std::FILE* out = stderr);

  // The first line: how many trials run now, on how many threads (or, `processes`, child
  // processes: kpam2 run --isolate).
  void Start(int threads, bool processes = false);
  // One finished trial.
  void TrialDone(const TrialRecord& record);
  // Redraws the terminal line (elapsed time and ETA move on); no-op for plain lines.
  void Refresh();
  // The summary line. `interrupted`: the run stopped before all trials were done.
  void Finish(bool interrupted);

  // "42s", "3m05s", "1h02m".
  static std::string FormatDuration(double seconds);

 private:
  std::string StatusLocked() const;
  void DrawLocked();
  double ElapsedLocked() const;

  const int total_;
  const int already_done_;
  const ProgressOptions options_;
  std::FILE* const out_;
  std::mutex mutex_;
  int done_ = 0;      // finished, including already_done_
  int failures_ = 0;  // failed, including already_failed
  std::string last_;   // the last finished trial, for plain lines
  std::string drawn_;  // the terminal line as last drawn
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_line_s_ = -1e9;  // plain lines: when the last one was printed
  bool pending_ = false;       // plain lines: trials finished since the last line
};

}  // namespace kpam2::experiment
