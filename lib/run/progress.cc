#include "run/progress.h"

#include <algorithm>
#include <cmath>

namespace kpam2::experiment {

SweepProgress::SweepProgress(int total, int already_done, int already_failed, const ProgressOptions& options,
                             std::FILE* out)
    : total_(total),
      already_done_(already_done),
      options_(options),
      out_(out),
      done_(already_done),
      failures_(already_failed) {}

std::string SweepProgress::FormatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%lds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}

double SweepProgress::ElapsedLocked() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

// "12/40 trials, 3 failed, 1m02s elapsed, ETA 2m10s" (ETA from this process's rate).
std::string SweepProgress::StatusLocked() const {
  const double elapsed = ElapsedLocked();
  const int done_now = done_ - already_done_;
  std::string eta = "--";
  if (done_ >= total_) {
    eta = "0s";
  } else if (done_now > 0) {
    eta = FormatDuration(elapsed / done_now * (total_ - done_));
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d/%d trials, %d failed, %s elapsed, ETA %s", done_, total_, failures_,
                FormatDuration(elapsed).c_str(), eta.c_str());
  return buf;
}

void SweepProgress::DrawLocked() {
  constexpr int kWidth = 24;
  const int filled = total_ > 0 ? kWidth * done_ / total_ : kWidth;
  const std::string line = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] " + StatusLocked();
  if (line == drawn_) return;
  drawn_ = line;
  std::fprintf(out_, "\r%s\033[K", line.c_str());
  std::fflush(out_);
}

void SweepProgress::Start(int threads, bool processes) {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const int to_run = total_ - already_done_;
  const std::string on = std::to_string(threads) + (processes ? " process" : " thread") +
                         (threads == 1 ? "" : processes ? "es" : "s") + (processes ? " (isolated)" : "");
  if (already_done_ > 0) {
    std::fprintf(out_, "kpam2: %d of %d trials already done; running %d on %s\n", already_done_, total_, to_run,
                 on.c_str());
  } else {
    std::fprintf(out_, "kpam2: running %d trials on %s\n", to_run, on.c_str());
  }
  if (options_.terminal) DrawLocked();
  std::fflush(out_);
}

void SweepProgress::TrialDone(const TrialRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  failures_ += !r.success;
  if (!options_.enabled) return;
  if (options_.terminal) {
    DrawLocked();
    return;
  }
  last_ = r.id + " " + (r.success ? std::string("success") : "failure (" + ToString(r.failure) + ")");
  pending_ = true;
  const double now = ElapsedLocked();
  if (now - last_line_s_ >= options_.interval_s) {
    std::fprintf(out_, "kpam2: %s; last %s\n", StatusLocked().c_str(), last_.c_str());
    std::fflush(out_);
    last_line_s_ = now;
    pending_ = false;
  }
}

void SweepProgress::Refresh() {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (options_.terminal) {
    DrawLocked();
  } else if (pending_ && ElapsedLocked() - last_line_s_ >= options_.interval_s) {
    std::fprintf(out_, "kpam2: %s; last %s\n", StatusLocked().c_str(), last_.c_str());
    std::fflush(out_);
    last_line_s_ = ElapsedLocked();
    pending_ = false;
  }
}

void SweepProgress::Finish(bool interrupted) {
  if (!options_.enabled) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (options_.terminal) {
    DrawLocked();
    std::fprintf(out_, "\n");
    drawn_.clear();
  }
  std::fprintf(out_, "kpam2: %s: %d/%d trials done (%d this run), %d failed, in %s\n",
               interrupted ? "interrupted" : "finished", done_, total_, done_ - already_done_, failures_,
               FormatDuration(ElapsedLocked()).c_str());
  std::fflush(out_);
}

}  // namespace kpam2::experiment
