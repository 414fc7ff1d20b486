#pragma once

#include <string>
#include <vector>

#include "robot/robot_model.h"

namespace kpam2::cli {

struct DemoOptions {
  std::string urdf = DefaultRobotUrdfPath();
  std::string out_dir = "results/demo";
};

struct RunOptions {
  std::string scenario;
  std::string out_dir;  // default results/<scenario name>
  bool quiet = false;
  int threads = 1;
};

// Each returns the process exit code; InputError propagates (→ exit code 2).
int RunDemo(const DemoOptions& options);
int RunRobotInfo(const std::string& urdf);
int RunRun(const RunOptions& options);
int RunValidate(const std::string& scenario);
int RunTable(const std::vector<std::string>& dirs);

}  // namespace kpam2::cli
