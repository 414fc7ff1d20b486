// The paper's first interface (Fig. 5, Sec. II-B): a perception module turns sensor data into
// oriented keypoints (and the wrist wrench re-expressed at a keypoint, Sec. II-C).
#pragma once

#include <vector>

#include "common/notation.h"
#include "control/joint_controller.h"

namespace kpam2 {

// What a perception module may look at: the robot's own sensors (joint encoders, wrist F/T).
// Ground truth of objects is deliberately absent.
struct SensorReadings {
  double time_s = 0;
  RobotState robot;                 // measured q, v and the link poses from forward kinematics
  Vector6 F_S_S = Vector6::Zero();  // wrist sensor reading [τ; f] at S, in S
};

struct PerceivedKeypoints {
  std::vector<OrientedKeypoint> keypoints;  // X_WK of every keypoint the module provides
  Vector6 F_K_K = Vector6::Zero();          // the wrench at the module's primary keypoint, in K
};

class Perception {
 public:
  virtual ~Perception() = default;
  virtual PerceivedKeypoints Calc(const RobotModel& model, const SensorReadings& sensors) const = 0;
};

}  // namespace kpam2
