// Tests for lib/render/png_writer: the background writer's files are byte for byte those of
// WritePng, every queued write lands, errors surface (at Write or at the next Flush), and a forked
// child writes its own files.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "render/png_writer.h"
#include "render/renderer.h"

namespace kpam2::render {
namespace {

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "kpam2_png_writer_test_" + name; }

std::string FileBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

// A 64 × 48 BGR image of seeded noise over a gradient (so that files differ and compress).
cv::Mat TestImage(unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat image(48, 64, CV_8UC3);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(4 * c), static_cast<uchar>(5 * r),
                                            static_cast<uchar>(rng() % 256));
    }
  }
  return image;
}

TEST(PngWriterTest, FilesEqualTheSynchronousOnesAndTheImageIsCopied) {
  PngWriter writer(3);
  std::vector<cv::Mat> images;
  for (unsigned i = 0; i < 12; ++i) images.push_back(TestImage(i));
  for (size_t i = 0; i < images.size(); ++i) {
    writer.Write(images[i], TempPath("async_" + std::to_string(i) + ".png"));
    EXPECT_LE(writer.pending(), 3u);
    images[i].setTo(cv::Scalar(0, 0, 0));  // after Write: the file must not see this
  }
  writer.Flush();
  EXPECT_EQ(writer.pending(), 0u);
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string sync_path = TempPath("sync_" + std::to_string(i) + ".png");
    const std::string async_path = TempPath("async_" + std::to_string(i) + ".png");
    WritePng(TestImage(static_cast<unsigned>(i)), sync_path);
    const std::string sync_bytes = FileBytes(sync_path);
    ASSERT_FALSE(sync_bytes.empty());
    EXPECT_EQ(FileBytes(async_path), sync_bytes) << async_path;
    std::remove(sync_path.c_str());
    std::remove(async_path.c_str());
  }
}

TEST(PngWriterTest, WritesFromManyThreadsAllLand) {
  PngWriter writer(2);
  constexpr int kThreads = 4, kEach = 6;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&writer, t]() {
      for (int i = 0; i < kEach; ++i) {
        writer.Write(TestImage(100 * t + i), TempPath("threads_" + std::to_string(t) + "_" + std::to_string(i) + ".png"));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  writer.Flush();
  for (int t = 0; t < kThreads; ++t) {
    for (int i = 0; i < kEach; ++i) {
      const std::string path = TempPath("threads_" + std::to_string(t) + "_" + std::to_string(i) + ".png");
      const cv::Mat read = cv::imread(path, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(read.empty()) << path;
      EXPECT_EQ(cv::norm(read, TestImage(100 * t + i), cv::NORM_INF), 0.0) << path;
      std::remove(path.c_str());
    }
  }
}

TEST(PngWriterTest, ErrorsSurface) {
  PngWriter writer;
  // A file that cannot be opened fails at once, naming it, as WritePng does.
  const std::string missing = "/nonexistent_kpam2_dir/out.png";
  try {
    writer.Write(TestImage(1), missing);
    FAIL() << "Write to a missing directory did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_THROW(writer.Write(cv::Mat(), TempPath("empty.png")), std::runtime_error);
  EXPECT_THROW(writer.Write(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)), TempPath("float.png")), std::runtime_error);
  // A write that fails later (the device is full) is reported by the next Flush, then forgotten.
  if (std::ofstream("/dev/full")) {
    writer.Write(TestImage(2), "/dev/full");
    try {
      writer.Flush();
      FAIL() << "Flush after a failed write did not throw";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(writer.Flush());
  }
  EXPECT_THROW(PngWriter(0), std::invalid_argument);
}

// The process's writer after fork(): the child's writes land (its own worker thread), and the
// parent's writer still works afterwards.
TEST(PngWriterTest, ForkedChildWritesItsOwnFiles) {
  const std::string before = TempPath("fork_parent_before.png"), child_path = TempPath("fork_child.png"),
                    after = TempPath("fork_parent_after.png");
  WritePngAsync(TestImage(7), before);  // starts the parent's worker thread
  FlushPendingWrites();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int status = 1;
    try {
      WritePngAsync(TestImage(8), child_path);
      FlushPendingWrites();
      const cv::Mat read = cv::imread(child_path, cv::IMREAD_UNCHANGED);
      if (!read.empty() && cv::norm(read, TestImage(8), cv::NORM_INF) == 0) status = 0;
    } catch (...) {
      status = 2;
    }
    ::_exit(status);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  WritePngAsync(TestImage(9), after);
  FlushPendingWrites();
  EXPECT_EQ(cv::norm(cv::imread(after, cv::IMREAD_UNCHANGED), TestImage(9), cv::NORM_INF), 0.0);
  for (const std::string& p : {before, child_path, after}) std::remove(p.c_str());
}

}  // namespace
}  // namespace kpam2::render
