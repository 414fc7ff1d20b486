#pragma once

#include <string>

#include "robot/robot_model.h"

namespace kpam2::cli {

struct DemoOptions {
  std::string urdf = DefaultRobotUrdfPath();
  std::string out_dir = "results/demo";
};

// Each returns the process exit code; InputError propagates (→ exit code 2).
int RunDemo(const DemoOptions& options);
int RunRobotInfo(const std::string& urdf);

}  // namespace kpam2::cli
