// PNG writing off the calling thread: the image is copied and the file opened at once, the
// encoding (the slow part, ~10× the cost of a render) and the writing happen on a worker thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace kpam2::render {

/// A bounded queue of PNG writes drained by one worker thread (started at the first Write).
/// The files are byte for byte what WritePng writes. Thread-safe: any number of threads may Write
/// and Flush concurrently.
///
/// Errors: what WritePng would reject before encoding (an unsupported image, a file that cannot be
/// opened, e.g. in a missing directory) is thrown by Write itself; failures of the encoding or of
/// the write are kept and thrown by the next Flush.
class PngWriter {
 public:
  /// `max_pending` ≥ 1: Write blocks while that many writes are queued or in progress.
  explicit PngWriter(size_t max_pending = 8);
  /// Waits for the pending writes; failures not yet reported by Flush go to stderr.
  ~PngWriter();

  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;

  /// Copies `image` (8- or 16-bit, 1, 3 or 4 channels, BGR(A) order), opens `path` for writing
  /// (truncating it) and queues the encoding. Throws std::runtime_error naming `path` if the image
  /// is unsupported or the file cannot be opened.
  void Write(const cv::Mat& image, const std::string& path);

  /// Returns once every write queued before the call has finished (the files are complete and
  /// closed). Throws std::runtime_error naming the first failed file if any write failed since
  /// the last Flush (and then forgets those failures).
  void Flush();

  /// Writes queued or in progress.
  size_t pending() const;

 private:
  struct Job {
    cv::Mat image;
    std::string path;
    std::ofstream file;
  };
  void Run();
  void StartWorkerLocked();

  const size_t max_pending_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;  // a job queued or finished, or stopping
  std::deque<Job> queue_;
  size_t in_progress_ = 0;
  bool stopping_ = false;
  std::vector<std::string> failures_;
  std::thread worker_;

  // In a child of fork(): forget the parent's queue and worker thread. mutex_ held.
  void ForgetInheritedLocked();

 public:
  /// This process's writer (used by WritePngAsync and FlushPendingWrites).
  static PngWriter& ForProcess();
};

/// Queues `image` for `path` on this process's PngWriter (see PngWriter::Write).
void WritePngAsync(const cv::Mat& image, const std::string& path);

/// Flushes this process's PngWriter (see PngWriter::Flush). Call it before reporting a run as
/// done, and in a forked child before it _exits (which skips static destructors). A child forked
/// while the parent's writer had pending writes leaves those to the parent: it starts with an
/// empty queue of its own.
void FlushPendingWrites();

}  // namespace kpam2::render
