#include "robot/kinematics.h"

#include <random>

#include <gtest/gtest.h>

#include "sensing/wrench.h"

namespace kpam2 {
namespace {

constexpr double kFdStep = 1e-7;
constexpr double kJacobianTol = 1e-6;

VectorX RandomQ(const RobotModel& m, std::mt19937_64& rng) {
  VectorX q(m.num_positions());
  const VectorX lo = m.PositionLower(), hi = m.PositionUpper();
  for (int i = 0; i < q.size(); ++i) q[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
  return q;
}

TEST(Kinematics, ZeroConfigurationIsTheStraightArm) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const auto X_WL = CalcLinkPoses(m, Isometry3::Identity(), VectorX::Zero(m.num_positions()));
  // Base → flange along z: 0.340 + 0.400 + 0.400 + 0.126 m (iiwa 7 R800 datasheet).
  EXPECT_NEAR(X_WL[m.LinkIndex("ft_sensor")].translation().z(), 1.266, 1e-12);
  EXPECT_NEAR(X_WL[m.LinkIndex("iiwa_link_2")].translation().z(), 0.340, 1e-12);
}

TEST(Kinematics, KeypointJacobianMatchesFiniteDifferences) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  std::mt19937_64 rng(7);
  const int tool = m.LinkIndex("gripper_tool");
  const Vector3 p_GK(0.01, -0.02, 0.08);  // a keypoint on a grasped object
  Matrix3 R_WA = Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  for (int trial = 0; trial < 20; ++trial) {
    const VectorX q = RandomQ(m, rng);
    const auto X_WL = CalcLinkPoses(m, Isometry3::Identity(), q);
    const Matrix6X J = CalcFrameJacobian(m, X_WL, tool, p_GK, R_WA);
    for (int i = 0; i < m.num_positions(); ++i) {
      VectorX qp = q, qm = q;
      qp[i] += kFdStep;
      qm[i] -= kFdStep;
      const auto Xp = CalcLinkPoses(m, Isometry3::Identity(), qp)[tool];
      const auto Xm = CalcLinkPoses(m, Isometry3::Identity(), qm)[tool];
      const Vector3 v_W = (Xp * p_GK - Xm * p_GK) / (2 * kFdStep);
      const Vector3 w_W = RotationToAxisAngle(Xp.linear() * Xm.linear().transpose()) / (2 * kFdStep);
      const Vector6 col = Spatial(R_WA.transpose() * w_W, R_WA.transpose() * v_W);
      EXPECT_LT((J.col(i) - col).norm(), kJacobianTol) << "joint " << i << " trial " << trial;
    }
  }
}

TEST(Kinematics, GravityCompensationIsTheGradientOfPotentialEnergy) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const Vector3 g_W(0, 0, -9.81);
  auto potential = [&](const VectorX& q) {
    const auto X_WL = CalcLinkPoses(m, Isometry3::Identity(), q);
    double U = 0;
    for (size_t i = 0; i < m.links().size(); ++i)
      U -= m.links()[i].inertia.mass * g_W.dot(X_WL[i] * m.links()[i].inertia.p_LCm);
    return U;
  };
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorX q = RandomQ(m, rng);
    const VectorX g = CalcGravityCompensation(m, CalcLinkPoses(m, Isometry3::Identity(), q), g_W);
    for (int i = 0; i < q.size(); ++i) {
      VectorX qp = q, qm = q;
      qp[i] += 1e-6;
      qm[i] -= 1e-6;
      EXPECT_NEAR(g[i], (potential(qp) - potential(qm)) / 2e-6, 1e-5);
    }
  }
  // The arm stretched out horizontally: joint 2 holds everything above it.
  VectorX q = VectorX::Zero(m.num_positions());
  q[1] = M_PI / 2;
  const VectorX g = CalcGravityCompensation(m, CalcLinkPoses(m, Isometry3::Identity(), q), g_W);
  EXPECT_GT(std::abs(g[1]), 40.0);
  EXPECT_NEAR(g[0], 0.0, 1e-9);
}

}  // namespace
}  // namespace kpam2
