// Keypoint perception of the paper's Sec. III-A: the keypoint on the grasped object is estimated
// once in the gripper frame (X_GK, from a camera detection and the gripper pose) and then tracked
// by forward kinematics; other keypoints (e.g. on a fixture) are static at their detected poses.
#pragma once

#include <string>

#include "perception/perception.h"

namespace kpam2 {

class KinematicKeypointTracker final : public Perception {
 public:
  // `grasped`: the keypoint name, its estimated pose X_GK in the tool link's frame G.
  // `static_keypoints`: keypoints of static objects, as detected (X_WK).
  KinematicKeypointTracker(int tool_link, int sensor_link, std::string grasped_name, const Isometry3& X_GK_estimate,
                           std::vector<OrientedKeypoint> static_keypoints);
  // keypoints[0] is the grasped keypoint; F_K_K is the wrist reading re-expressed at it.
  PerceivedKeypoints Calc(const RobotModel& model, const SensorReadings& sensors) const override;
  const Isometry3& X_GK() const { return X_GK_; }

 private:
  int tool_link_;
  int sensor_link_;
  std::string name_;
  Isometry3 X_GK_;
  std::vector<OrientedKeypoint> static_;
};

}  // namespace kpam2
