#include "sim/bullet_convert.h"

#include <gtest/gtest.h>

namespace kpam2::sim {
namespace {

TEST(BulletConvert, LinkedLibraryIsDoublePrecision) {
  // Fails if the float Bullet libraries were linked against double headers (or vice versa).
  EXPECT_EQ(LinkedBulletScalarBytes(), 8);
}

TEST(BulletConvert, QuaternionOrderAndPosesRoundTrip) {
  const Quaternion q(Eigen::AngleAxisd(0.9, Vector3(0.2, -1, 0.4).normalized()));
  const btQuaternion b = ToBt(q);
  EXPECT_DOUBLE_EQ(b.w(), q.w());
  EXPECT_DOUBLE_EQ(b.x(), q.x());
  Isometry3 X = Isometry3::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Vector3(1, -2, 3);
  const Isometry3 back = FromBt(ToBt(X));
  EXPECT_LT((back.matrix() - X.matrix()).norm(), 1e-12);
  // A point transformed by Bullet and by Eigen lands at the same place.
  const Vector3 p(0.3, 0.1, -0.7);
  EXPECT_LT((FromBt(ToBt(X) * ToBt(p)) - X * p).norm(), 1e-12);
}

}  // namespace
}  // namespace kpam2::sim
