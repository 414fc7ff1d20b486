#include "perception/kinematic_tracker.h"

#include "sensing/wrench.h"

namespace kpam2 {

KinematicKeypointTracker::KinematicKeypointTracker(int tool_link, int sensor_link, std::string grasped_name,
                                                   const Isometry3& X_GK_estimate,
                                                   std::vector<OrientedKeypoint> static_keypoints)
    : tool_link_(tool_link),
      sensor_link_(sensor_link),
      name_(std::move(grasped_name)),
      X_GK_(X_GK_estimate),
      static_(std::move(static_keypoints)) {}

PerceivedKeypoints KinematicKeypointTracker::Calc(const RobotModel& model, const SensorReadings& sensors) const {
  PerceivedKeypoints out;
  const Isometry3& X_WG = sensors.robot.X_WL[tool_link_];
  const Isometry3& X_WS = sensors.robot.X_WL[sensor_link_];
  out.keypoints.push_back({name_, X_WG * X_GK_});
  for (const auto& k : static_) out.keypoints.push_back(k);
  const Isometry3 X_SK = X_WS.inverse() * X_WG * X_GK_;
  out.F_K_K = ShiftWrenchToFrame(X_SK, sensors.F_S_S);
  return out;
}

}  // namespace kpam2
