// kPAM's pick planning: the keypoint target solver and the top-down grasp planner.
#include <gtest/gtest.h>

#include <random>

#include "planning/grasp_planner.h"
#include "planning/kpam_target.h"

namespace kpam2::planning {
namespace {

Isometry3 Pose(const Vector3& p, double angle, const Vector3& axis) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(KpamTarget, AReachableTargetIsMetToAMicrometre) {
  KpamTargetProblem p;
  p.X_WK = {Pose(Vector3(0.4, -0.2, 0.1), 0.7, Vector3(1, 2, 3))};
  KeypointPointTerm pt;
  pt.target_W = Vector3(0.6, 0.1, 0.07);
  p.points = {pt};
  KeypointAxisTerm z;
  z.axis_K = Vector3::UnitZ();
  z.target_W = -Vector3::UnitZ();
  KeypointAxisTerm x;
  x.axis_K = Vector3::UnitX();
  x.target_W = Vector3(1, 1, 0).normalized();
  p.axes = {z, x};
  const KpamTargetResult r = SolveKpamTarget(p);
  ASSERT_TRUE(r.feasible) << r.detail;
  const Isometry3 X = r.T * p.X_WK[0];
  EXPECT_LT((X.translation() - pt.target_W).norm(), 1e-6);
  EXPECT_LT((X.linear().col(2) + Vector3::UnitZ()).norm(), 1e-6);
  EXPECT_LT((X.linear().col(0) - x.target_W).norm(), 1e-6);
}

TEST(KpamTarget, ToleranceLeavesTheKeypointWhereItIsWhenInside) {
  KpamTargetProblem p;
  p.X_WK = {Pose(Vector3(0.5, 0, 0.1), 0, Vector3::UnitZ())};
  KeypointPointTerm pt;
  pt.target_W = Vector3(0.5, 0.003, 0.1);
  pt.tolerance_m = 0.005;  // already within 5 mm
  p.points = {pt};
  const KpamTargetResult r = SolveKpamTarget(p);
  ASSERT_TRUE(r.feasible);
  EXPECT_LE(((r.T * p.X_WK[0]).translation() - pt.target_W).norm(), 0.005 + 1e-9);
}

TEST(KpamTarget, TwoKeypointsCannotMeetTargetsFartherApartThanTheyAre) {
  KpamTargetProblem p;
  p.X_WK = {Pose(Vector3(0, 0, 0), 0, Vector3::UnitZ()), Pose(Vector3(0.01, 0, 0), 0, Vector3::UnitZ())};
  KeypointPointTerm a, b;
  a.keypoint = 0;
  a.target_W = Vector3(0.5, 0, 0.1);
  a.tolerance_m = 0.001;
  b.keypoint = 1;
  b.target_W = Vector3(0.55, 0, 0.1);  // 50 mm from a's target, the keypoints are 10 mm apart
  b.tolerance_m = 0.001;
  p.points = {a, b};
  const KpamTargetResult r = SolveKpamTarget(p);
  EXPECT_FALSE(r.feasible);
  EXPECT_NEAR(r.max_violation, 0.019, 0.002);  // (50 − 10 − 2 mm) shared by the two
  EXPECT_FALSE(r.detail.empty());
}

// Points on the surface of a box (centre c, sizes s, yaw) standing on the table, as a camera
// above would see them: the top face and the upper sides.
std::vector<Vector3> BoxCloud(const Vector3& c, const Vector3& size, double yaw, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0, 0.0003);
  const Matrix3 R = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  std::vector<Vector3> pts;
  for (int i = 0; i < 4000; ++i) {
    Vector3 p(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
    const int face = i % 5;  // top, ±x, ±y
    if (face == 0) p.z() = 0.5 * size.z();
    if (face == 1 || face == 2) p.x() = (face == 1 ? 0.5 : -0.5) * size.x();
    if (face == 3 || face == 4) p.y() = (face == 3 ? 0.5 : -0.5) * size.y();
    pts.push_back(c + R * p + Vector3(noise(rng), noise(rng), noise(rng)));
  }
  return pts;
}

TEST(GraspPlanner, AGraspOnAKnownBoxClosesAcrossItsNarrowSideAtItsCentre) {
  std::mt19937_64 rng(3);
  const double yaw = 0.6;
  const Vector3 c(0.45, -0.2, 0.05);
  const std::vector<Vector3> cloud = BoxCloud(c, Vector3(0.040, 0.018, 0.10), yaw, rng);
  const GraspPlan g = PlanTopGrasp(cloud, 0.0);
  ASSERT_TRUE(g.ok) << g.detail;
  EXPECT_NEAR(g.width_m, 0.018, 0.0015);  // the camera noise widens it a little
  const Vector3 y_box = Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Vector3::UnitY();
  EXPECT_GT(std::abs(g.X_WG.linear().col(0).dot(y_box)), std::cos(1.0 * M_PI / 180));  // closes across y
  EXPECT_LT((g.X_WG.translation().head<2>() - c.head<2>()).norm(), 0.0005);
  EXPECT_LT(g.X_WG.linear().col(2).z(), -0.999);  // from above
  // Fingertips 15 mm beyond G, 20 mm below the top (0.10 m).
  EXPECT_NEAR(g.X_WG.translation().z() - 0.015, 0.10 - 0.020, 0.001);
}

TEST(GraspPlanner, ALyingPegIsHeldAcrossItsHandleAtTheEndAwayFromItsTip) {
  // A peg lying along u (yaw 0.3): a 14 mm shaft from the tip at the origin to 60 mm, then a
  // handle 30 mm long, 26 mm wide and 16 mm high, both on the table.
  std::mt19937_64 rng(5);
  const double yaw = 0.3;
  const Vector3 u = Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Vector3::UnitX();
  const Vector3 tip(0.44, -0.26, 0.0);
  std::vector<Vector3> cloud = BoxCloud(tip + 0.030 * u + Vector3(0, 0, 0.007), Vector3(0.060, 0.014, 0.014), yaw, rng);
  const std::vector<Vector3> handle = BoxCloud(tip + 0.075 * u + Vector3(0, 0, 0.008), Vector3(0.030, 0.026, 0.016), yaw, rng);
  cloud.insert(cloud.end(), handle.begin(), handle.end());
  const GripperGeometry gripper;
  const GraspPlan g = PlanTopGraspAtEnd(cloud, 0.0, u, gripper);
  ASSERT_TRUE(g.ok) << g.detail;
  EXPECT_NEAR(g.width_m, 0.026, 0.0015);                                   // across the handle
  EXPECT_LT(std::abs(g.X_WG.linear().col(0).dot(u)), std::sin(1.0 * M_PI / 180));  // closes across the axis
  // The pads' centre 2 mm + half a pad (10 mm) in from the handle's end at 90 mm, on the axis.
  const Vector3 d = g.X_WG.translation() - tip;
  EXPECT_NEAR(d.dot(u), 0.090 - gripper.end_inset_m - 0.5 * gripper.pad_width_m, 0.001);
  EXPECT_LT(std::abs(d.dot(Vector3(-u.y(), u.x(), 0))), 0.0005);
  // Fingertips at the table clearance (the handle is 16 mm high, less than the 20 mm depth).
  EXPECT_NEAR(g.X_WG.translation().z() - gripper.finger_beyond_tool_m, gripper.tip_clearance_m, 1e-9);
  // Told the axis is vertical, it refuses.
  EXPECT_FALSE(PlanTopGraspAtEnd(cloud, 0.0, Vector3::UnitZ(), gripper).ok);
}

TEST(GraspPlanner, AnObjectWiderThanTheStrokeIsRefused) {
  std::mt19937_64 rng(4);
  const GraspPlan g = PlanTopGrasp(BoxCloud(Vector3(0.5, 0, 0.03), Vector3(0.2, 0.15, 0.06), 0, rng), 0.0);
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.detail.find("stroke"), std::string::npos) << g.detail;
}

}  // namespace
}  // namespace kpam2::planning
