#include "robot/ik_branches.h"

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

// A reaching posture of the iiwa (elbow bent, the hand out in front and pointing down).
VectorX Reaching(const RobotModel& m) {
  VectorX q = VectorX::Zero(m.num_positions());
  q[1] = 0.6;
  q[3] = -1.4;
  q[4] = 0.3;
  q[5] = 1.1;
  return q;
}

double PoseDistance(const Isometry3& a, const Isometry3& b) {
  return (a.translation() - b.translation()).norm() + Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(IkBranches, TheWristFlipsPutTheHandWhereTheSeedDoes) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const int tool = m.LinkIndex("gripper_tool");
  VectorX q = Reaching(m);
  q[6] = 0.4;
  const std::vector<VectorX> seeds = WristBranchSeeds(m, tool, q);
  // The seed, its last joint at 0.4 − π (0.4 + π is beyond its 3.05 rad limit), and the wrist
  // flipped: joint 5 at 0.3 − π, joint 6 at −1.1, joint 7 at 0.4 − π.
  ASSERT_EQ(seeds.size(), 3u);
  EXPECT_NEAR(seeds[1][6], 0.4 - M_PI, 1e-12);
  EXPECT_NEAR(seeds[2][4], 0.3 - M_PI, 1e-12);
  EXPECT_NEAR(seeds[2][5], -1.1, 1e-12);
  EXPECT_NEAR(seeds[2][6], 0.4 - M_PI, 1e-12);
  EXPECT_EQ((seeds[0] - q).norm(), 0.0);
  const VectorX lo = m.PositionLower(), hi = m.PositionUpper();
  const Isometry3 X_WG = CalcLinkPoses(m, Isometry3::Identity(), q)[tool];
  for (size_t k = 1; k < seeds.size(); ++k) {
    EXPECT_TRUE((seeds[k].array() >= lo.array()).all() && (seeds[k].array() <= hi.array()).all()) << k;
    const Isometry3 X_WG_k = CalcLinkPoses(m, Isometry3::Identity(), seeds[k])[tool];
    // Joints 5–7 flipped: the same hand pose. Joint 7 alone turned by π: the hand turned about
    // joint 7's axis, in the same place.
    if (k == 2) EXPECT_LT(PoseDistance(X_WG_k, X_WG), 1e-9) << k;
    else {
      EXPECT_NEAR((X_WG_k.translation() - X_WG.translation()).norm(), 0.0, 1e-9) << k;
      // (The tool's z lies along joint 7's axis: the hand turned by π about it.)
      const Eigen::AngleAxisd turn(X_WG.linear().transpose() * X_WG_k.linear());
      EXPECT_NEAR(turn.angle(), M_PI, 1e-9) << k;
      EXPECT_NEAR(std::abs(turn.axis().z()), 1.0, 1e-9) << k;
    }
  }
}

TEST(IkBranches, AHandTurnedBeyondTheLastJointsLimitIsReachedOnTheOtherBranch) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const int tool = m.LinkIndex("gripper_tool");
  VectorX seed = Reaching(m);
  seed[6] = 2.9;  // near joint 7's 3.05 rad limit
  // The hand as the seed has it, turned 0.6 rad further about joint 7: beyond the limit on the
  // seed's branch, at 3.5 − 2π on the other.
  VectorX q_want = seed;
  q_want[6] = 3.5 - 2 * M_PI;
  const Isometry3 X_WG_want = CalcLinkPoses(m, Isometry3::Identity(), q_want)[tool];
  const IkResult local = SolveInverseKinematics(m, Isometry3::Identity(), tool, Isometry3::Identity(), X_WG_want, seed, 1500);
  EXPECT_FALSE(local.converged);
  const IkResult r =
      SolveInverseKinematicsOverBranches(m, Isometry3::Identity(), tool, Isometry3::Identity(), X_WG_want, seed, 1500);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(PoseDistance(CalcLinkPoses(m, Isometry3::Identity(), r.q)[tool], X_WG_want), 1e-5);
  EXPECT_TRUE((r.q.array() >= m.PositionLower().array()).all() && (r.q.array() <= m.PositionUpper().array()).all());
}

TEST(IkBranches, APoseReachableFromTheSeedIsSolvedAsTheLocalSolveSolvesIt) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const int tool = m.LinkIndex("gripper_tool");
  const VectorX seed = Reaching(m);
  VectorX q_want = seed;
  q_want[0] += 0.2;
  q_want[6] += 0.3;
  const Isometry3 X_WG_want = CalcLinkPoses(m, Isometry3::Identity(), q_want)[tool];
  const IkResult local = SolveInverseKinematics(m, Isometry3::Identity(), tool, Isometry3::Identity(), X_WG_want, seed, 1500);
  const IkResult r =
      SolveInverseKinematicsOverBranches(m, Isometry3::Identity(), tool, Isometry3::Identity(), X_WG_want, seed, 1500);
  ASSERT_TRUE(local.converged);
  EXPECT_EQ((r.q - local.q).norm(), 0.0);
}

}  // namespace
}  // namespace kpam2
