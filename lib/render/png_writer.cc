#include "render/png_writer.h"

#include <pthread.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "render/renderer.h"

namespace kpam2::render {
namespace {

// What WritePng checks before encoding; throws naming `path`.
void CheckPngImage(const cv::Mat& image, const std::string& path) {
  const int depth = image.depth();
  const int channels = image.channels();
  const bool supported = !image.empty() && image.dims == 2 &&
                         ((depth == CV_8U && (channels == 1 || channels == 3 || channels == 4)) ||
                          (depth == CV_16U && (channels == 1 || channels == 3 || channels == 4)));
  if (!supported) {
    throw std::runtime_error("WritePng: unsupported or empty image for '" + path +
                             "' (need CV_8U or CV_16U with 1, 3 or 4 channels)");
  }
}

std::ofstream OpenPng(const std::string& path) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error("WritePng: cannot open '" + path + "' for writing");
  return file;
}

// Encodes `image` (checked) into the open `file` and closes it; throws naming `path`.
void EncodeInto(const cv::Mat& image, const std::string& path, std::ofstream& file) {
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".png", image, bytes)) {
      throw std::runtime_error("WritePng: PNG encoding failed for '" + path + "'");
    }
  } catch (const cv::Exception& e) {
    throw std::runtime_error("WritePng: PNG encoding failed for '" + path + "': " + e.what());
  }
  file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) throw std::runtime_error("WritePng: failed writing '" + path + "'");
}

}  // namespace

void WritePng(const cv::Mat& image, const std::string& path) {
  CheckPngImage(image, path);
  std::ofstream file = OpenPng(path);
  EncodeInto(image, path, file);
}

// ------------------------------------------------------------------------------------------------
// Depth and segmentation images to write (declared in renderer.h, as WritePng is)

cv::Mat DepthToMillimetres16(const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1) {
    throw std::invalid_argument("DepthToMillimetres16: depth image must be CV_32FC1");
  }
  cv::Mat mm(depth_m.rows, depth_m.cols, CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* src = depth_m.ptr<float>(r);
    uint16_t* dst = mm.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float millimetres = src[c] * 1000.0f;
      // Written so that NaN fails the test and becomes 0.
      dst[c] = (millimetres > 0.0f && millimetres <= 65535.0f)
                   ? static_cast<uint16_t>(std::lround(millimetres))
                   : uint16_t{0};
    }
  }
  return mm;
}

void WriteDepthPng(const cv::Mat& depth_m, const std::string& path) {
  WritePng(DepthToMillimetres16(depth_m), path);
}

cv::Mat ColorizeSegmentation(const cv::Mat& segmentation) {
  if (segmentation.type() != CV_32SC1) {
    throw std::invalid_argument("ColorizeSegmentation: segmentation image must be CV_32SC1");
  }
  // Hue steps by the golden ratio so that consecutive ids differ strongly; value alternates.
  auto colour_of = [](int id) {
    const double hue = std::fmod(id * 0.6180339887498949, 1.0) * 6.0;  // sector in [0, 6)
    const double s = 0.85;
    const double v = (id % 2 == 0) ? 0.95 : 0.75;
    const int sector = static_cast<int>(hue);
    const double frac = hue - sector;
    const double p = v * (1 - s), q = v * (1 - s * frac), t = v * (1 - s * (1 - frac));
    double r = v, g = t, b = p;
    switch (sector) {
      case 0: r = v; g = t; b = p; break;
      case 1: r = q; g = v; b = p; break;
      case 2: r = p; g = v; b = t; break;
      case 3: r = p; g = q; b = v; break;
      case 4: r = t; g = p; b = v; break;
      default: r = v; g = p; b = q; break;
    }
    return cv::Vec3b(static_cast<uchar>(std::lround(b * 255)),
                     static_cast<uchar>(std::lround(g * 255)),
                     static_cast<uchar>(std::lround(r * 255)));
  };
  cv::Mat bgr(segmentation.rows, segmentation.cols, CV_8UC3);
  int last_id = -1;
  cv::Vec3b last_colour(0, 0, 0);
  for (int r = 0; r < segmentation.rows; ++r) {
    const int32_t* src = segmentation.ptr<int32_t>(r);
    cv::Vec3b* dst = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < segmentation.cols; ++c) {
      const int id = src[c];
      if (id < 0) {
        dst[c] = cv::Vec3b(0, 0, 0);
        continue;
      }
      if (id != last_id) {
        last_id = id;
        last_colour = colour_of(id);
      }
      dst[c] = last_colour;
    }
  }
  return bgr;
}

// ------------------------------------------------------------------------------------------------
// PngWriter

PngWriter::PngWriter(size_t max_pending) : max_pending_(max_pending) {
  if (max_pending == 0) throw std::invalid_argument("PngWriter: max_pending must be at least 1");
}

PngWriter::~PngWriter() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    stopping_ = true;
    changed_.notify_all();
  }
  if (worker_.joinable()) worker_.join();  // the worker drains the queue before it stops
  for (const std::string& failure : failures_) std::fprintf(stderr, "kpam2: %s\n", failure.c_str());
}

void PngWriter::StartWorkerLocked() {
  if (!worker_.joinable()) worker_ = std::thread([this]() { Run(); });
}

void PngWriter::Write(const cv::Mat& image, const std::string& path) {
  CheckPngImage(image, path);
  Job job{image.clone(), path, OpenPng(path)};
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&]() { return queue_.size() + in_progress_ < max_pending_; });
  queue_.push_back(std::move(job));
  StartWorkerLocked();
  changed_.notify_all();
}

void PngWriter::Flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&]() { return queue_.empty() && in_progress_ == 0; });
  if (failures_.empty()) return;
  std::string message = failures_.front();
  if (failures_.size() > 1) message += " (and " + std::to_string(failures_.size() - 1) + " more failed PNG writes)";
  failures_.clear();
  throw std::runtime_error(message);
}

size_t PngWriter::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size() + in_progress_;
}

void PngWriter::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [&]() { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and nothing left to write
    Job job = std::move(queue_.front());
    queue_.pop_front();
    ++in_progress_;
    lock.unlock();
    std::string failure;
    try {
      EncodeInto(job.image, job.path, job.file);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    job = Job{};  // release the image and the file before counting the write as done
    lock.lock();
    if (!failure.empty()) failures_.push_back(failure);
    --in_progress_;
    changed_.notify_all();
  }
}

// A child of fork() has the parent's memory but only the forking thread: the worker thread and
// the parent's queue are not its own. mutex_ is held (locked before the fork by the forking
// thread, see ForProcess).
void PngWriter::ForgetInheritedLocked() {
  queue_.clear();  // closes the child's copies of the files; the parent writes them
  in_progress_ = 0;
  failures_.clear();
  // The handle names a thread that does not exist here: drop it without joining or detaching.
  new (&worker_) std::thread();
  new (&changed_) std::condition_variable();
}

PngWriter& PngWriter::ForProcess() {
  static PngWriter writer(16);
  static const bool registered = []() {
    // Hold the writer's lock across fork() so that the child never inherits it locked by a thread
    // it does not have.
    pthread_atfork([]() { writer.mutex_.lock(); }, []() { writer.mutex_.unlock(); },
                   []() {
                     writer.ForgetInheritedLocked();
                     writer.mutex_.unlock();
                   });
    return true;
  }();
  (void)registered;
  return writer;
}

void WritePngAsync(const cv::Mat& image, const std::string& path) { PngWriter::ForProcess().Write(image, path); }

void FlushPendingWrites() { PngWriter::ForProcess().Flush(); }

}  // namespace kpam2::render
