#include "control/velocity_controller.h"

#include <random>

#include <gtest/gtest.h>

#include "robot/kinematics.h"

namespace kpam2 {
namespace {

TEST(Dls, UnboundedSolutionIsTheDampedPseudoInverse) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  Matrix6X J(6, 7);
  for (int i = 0; i < J.size(); ++i) J.data()[i] = n(rng);
  Vector6 V;
  for (int i = 0; i < 6; ++i) V[i] = n(rng);
  const VectorX big = VectorX::Constant(7, 1e9);
  const VectorX qd = SolveBoundedDls(J, V, 1e-6, -big, big);
  EXPECT_LT((J * qd - V).norm(), 1e-8);  // a redundant, full-rank J reaches V exactly
}

TEST(Dls, RespectsBoundsAndStillReducesTheError) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n(0, 1);
  Matrix6X J(6, 7);
  for (int i = 0; i < J.size(); ++i) J.data()[i] = n(rng);
  Vector6 V;
  for (int i = 0; i < 6; ++i) V[i] = 3 * n(rng);
  const VectorX lim = VectorX::Constant(7, 0.3);
  const VectorX qd = SolveBoundedDls(J, V, 1e-3, -lim, lim);
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(qd[i]), 0.3 + 1e-12);
  EXPECT_LT((J * qd - V).norm(), V.norm());
}

TEST(VelocityController, StopsAJointAtItsPositionLimit) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  RobotState s;
  s.q = VectorX::Zero(m.num_positions());
  s.q[1] = m.PositionUpper()[1] - 0.03;  // at the margin
  s.v = VectorX::Zero(m.num_positions());
  s.X_WL = CalcLinkPoses(m, Isometry3::Identity(), s.q);
  AttachedFrame K{m.LinkIndex("gripper_tool"), Isometry3::Identity()};
  KeypointCommand c;
  // Ask for the motion joint 2 would make going further.
  const Matrix6X J = CalcFrameJacobian(m, s.X_WL, K.link, Vector3::Zero(), Matrix3::Identity());
  c.V_WK_W = J.col(1) * 0.5;
  const JointCommand out = VelocityController().Calc(m, s, K, c, 1e-3);
  ASSERT_EQ(out.values.size(), 7);
  EXPECT_LE(out.values[1], 1e-9);
}

}  // namespace
}  // namespace kpam2
