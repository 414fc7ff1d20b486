#include "control/torque_controller.h"

#include <gtest/gtest.h>

#include "robot/kinematics.h"

namespace kpam2 {
namespace {

TEST(TorqueController, ZeroWrenchAtRestIsPureGravityCompensation) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  RobotState s;
  s.q = VectorX::Zero(m.num_positions());
  s.q[1] = 0.6;
  s.q[3] = -1.2;
  s.v = VectorX::Zero(m.num_positions());
  s.X_WL = CalcLinkPoses(m, Isometry3::Identity(), s.q);
  AttachedFrame K{m.LinkIndex("gripper_tool"), Isometry3::Identity()};
  KeypointCommand c;
  c.type = KeypointCommand::Type::kWrench;
  const JointCommand out = TorqueController().Calc(m, s, K, c, 1e-3);
  const VectorX g = CalcGravityCompensation(m, s.X_WL, Vector3(0, 0, -9.81));
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(out.values[i], g[i], 1e-12);
}

TEST(TorqueController, ImpedancePullsTowardsTheReference) {
  TorqueControllerParams p;
  KeypointCommand c;
  c.type = KeypointCommand::Type::kImpedance;
  c.X_WK_ref.translation() = Vector3(0.01, 0, 0);
  const Vector6 F = CalcImpedanceWrench(p, Isometry3::Identity(), Vector6::Zero(), c);
  EXPECT_NEAR(F[3], 0.01 * p.translational_stiffness_N_per_m.x(), 1e-9);
  EXPECT_NEAR(Angular(F).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace kpam2
