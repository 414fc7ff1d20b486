// Facts about 0.2 mm-clearance insertion of box geometry in this Bullet build (DESIGN.md).
#include <gtest/gtest.h>

#include "sim_fixtures.h"

namespace kpam2::sim {
namespace {

constexpr double kSide = 0.020;        // peg side (m)
constexpr double kClearance = 0.0002;  // total clearance (m): hole = peg + 0.2 mm
constexpr double kDepth = 0.030;       // hole depth (m)

// Drops a free peg from 5 mm above a hole at offset dx and returns how deep its tip gets (m).
double DropPegDepth(double dx) {
  const RobotModel m = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  World world(m, Isometry3::Identity(), WorldParams{});
  world.AddBody(testing::Table());
  Isometry3 X_WH = Isometry3::Identity();
  X_WH.translation() = Vector3(0.6, 0.3, kDepth + 0.01);
  world.AddBody(testing::SquareHole(kSide + kClearance, kDepth, X_WH));
  Isometry3 X_WP = X_WH;  // the peg's tip frame: z out of the tip, pointing down into the hole
  X_WP.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_WP.translation() += Vector3(dx, 0, 0.005);
  const int peg = world.AddBody(testing::SquarePeg(kSide, 0.06, 0.1, X_WP));
  for (int i = 0; i < 1500; ++i) world.Step();
  return X_WH.translation().z() - world.BodyPose(peg).translation().z();
}

TEST(Insertion, AlignedPegDropsIntoATwoTenthsMillimetreHole) {
  EXPECT_GT(DropPegDepth(0.0), kDepth - 0.001);  // reaches the floor
}

TEST(Insertion, PegSixTenthsOffCentreWithoutChamferDoesNotGoIn) {
  EXPECT_LT(DropPegDepth(0.0006), 0.005);
}

}  // namespace
}  // namespace kpam2::sim
