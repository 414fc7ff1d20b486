// The keyframes of a run (the generic trial's render hook, lib/tasks/trial.h, writing through the background PNG
// writer) are all on disk, complete, when RunScenario returns: with worker threads, and with
// --isolate, where each child must flush before it exits. Run each case in a process of its own
// (see CMakeLists.txt: a process that has rendered cannot fork a renderer).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "run/runner.h"
#include "scenario/scenario.h"
#include "results/trial_record.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;

void ExpectAllKeyframes(bool isolate, int threads) {
  const std::string src = KPAM2_SOURCE_DIR;
  const Scenario scenario = LoadScenario(src + "/tests/data/scenarios/tiny.json", src + "/objects");
  RunOptions o;
  o.out_dir = ::testing::TempDir() + "kpam2_keyframes_" + std::to_string(isolate) + "_" + std::to_string(threads);
  o.progress = false;
  o.existing = ExistingResults::kOverwrite;
  o.isolate = isolate;
  o.threads = threads;
  o.render = RenderMode::kKeyframes;
  o.render_sample = 1000;  // every trial
  const RunResult result = RunScenario(scenario, o);
  ASSERT_FALSE(result.records.empty());
  for (const TrialRecord& r : result.records) {
    const std::string stem = o.out_dir + "/renders/" + r.method + "_" + std::to_string(r.trial);
    for (const char* which : {"_first.png", "_contact.png", "_last.png"}) {
      const cv::Mat image = cv::imread(stem + which, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(image.empty()) << stem + which << " missing or cut short";
      EXPECT_EQ(image.cols, 640);
      EXPECT_EQ(image.rows, 480);
      EXPECT_EQ(image.type(), CV_8UC3);
    }
  }
  fs::remove_all(o.out_dir);
}

TEST(KeyframesTest, AllLandBeforeTheRunReturns) { ExpectAllKeyframes(false, 2); }

TEST(KeyframesTest, AllLandFromIsolatedChildren) { ExpectAllKeyframes(true, 2); }

}  // namespace
}  // namespace kpam2::experiment
