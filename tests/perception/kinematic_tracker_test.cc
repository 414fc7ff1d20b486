#include "perception/kinematic_tracker.h"

#include <gtest/gtest.h>

#include "robot/kinematics.h"

namespace kpam2 {
namespace {

TEST(KinematicTracker, KeypointFollowsTheGripperAndWrenchMovesToIt) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const int tool = m.LinkIndex("gripper_tool");
  const int sensor = m.ChildLinkOfJoint("wrist_ft_joint");
  Isometry3 X_GK = Isometry3::Identity();
  X_GK.translation() = Vector3(0, 0, 0.1);
  const KinematicKeypointTracker tracker(tool, sensor, "peg_end", X_GK, {});
  SensorReadings r;
  r.robot.q = VectorX::Zero(m.num_positions());
  r.robot.q[1] = 0.4;
  r.robot.v = VectorX::Zero(m.num_positions());
  r.robot.X_WL = CalcLinkPoses(m, Isometry3::Identity(), r.robot.q);
  // A contact pushes on the keypoint along S's x with 2 N: the sensor sees the lever torque.
  const Isometry3 X_SK = r.robot.X_WL[sensor].inverse() * r.robot.X_WL[tool] * X_GK;
  const Vector3 f_S(2, 0, 0);
  r.F_S_S = Spatial(X_SK.translation().cross(f_S), f_S);
  const PerceivedKeypoints out = tracker.Calc(m, r);
  ASSERT_EQ(out.keypoints.size(), 1u);
  EXPECT_LT((out.keypoints[0].X_WK.translation() - (r.robot.X_WL[tool] * X_GK).translation()).norm(), 1e-12);
  EXPECT_LT(Angular(out.F_K_K).norm(), 1e-12);  // no torque about the contact point itself
  EXPECT_NEAR(Linear(out.F_K_K).norm(), 2.0, 1e-12);
}

}  // namespace
}  // namespace kpam2
