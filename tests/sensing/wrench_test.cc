#include "sensing/wrench.h"

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

TEST(Wrench, PureForceBelowTheSensorCreatesTheLeverTorque) {
  // Sensor S, keypoint K 0.1 m below along S's z. A contact at K pushes up with 10 N.
  // The sensor sees f = (0,0,10) and τ = 0 (force along the lever). Now push sideways at K:
  // f = (5,0,0) at K gives at S τ = p_SK × f = (0,0,-0.1) × (5,0,0) = (0,-0.5,0).
  Isometry3 X_SK = Isometry3::Identity();
  X_SK.translation() = Vector3(0, 0, -0.1);
  const Vector6 F_S_S = Spatial(Vector3(0, -0.5, 0), Vector3(5, 0, 0));
  const Vector6 F_K_K = ShiftWrenchToFrame(X_SK, F_S_S);
  EXPECT_NEAR((Linear(F_K_K) - Vector3(5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(Angular(F_K_K).norm(), 0, 1e-12);  // the virtual sensor at K sees no torque
}

TEST(Wrench, RotatedKeypointFrameReExpressesTheForce) {
  // K rotated 90° about S's x: K's y is S's z. A force along S's z is along K's y.
  Isometry3 X_SK = Isometry3::Identity();
  X_SK.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3::UnitX()).toRotationMatrix();
  X_SK.translation() = Vector3(0.2, 0, 0);
  const Vector6 F_S_S = Spatial(Vector3::Zero(), Vector3(0, 0, 3));
  const Vector6 F_K_K = ShiftWrenchToFrame(X_SK, F_S_S);
  EXPECT_NEAR((Linear(F_K_K) - Vector3(0, 3, 0)).norm(), 0, 1e-12);
  // τ_K = τ_S + p_KS × f = (-0.2,0,0) × (0,0,3) = (0, 0.6, 0) in S → in K: S's y is K's -z.
  EXPECT_NEAR((Angular(F_K_K) - Vector3(0, 0, -0.6)).norm(), 0, 1e-12);
}

TEST(Wrench, ShiftingBackAndForthIsTheIdentity) {
  Isometry3 X_SK = Isometry3::Identity();
  X_SK.linear() = Eigen::AngleAxisd(0.7, Vector3(1, -2, 0.5).normalized()).toRotationMatrix();
  X_SK.translation() = Vector3(0.03, -0.05, 0.12);
  Vector6 F;
  F << 0.1, -0.2, 0.3, 4, -5, 6;
  const Vector6 back = ShiftWrenchToFrame(X_SK.inverse(), ShiftWrenchToFrame(X_SK, F));
  EXPECT_LT((back - F).norm(), 1e-12);
}

TEST(Wrench, VelocityShiftAddsTheLeverVelocity) {
  const Vector6 V = Spatial(Vector3(0, 0, 2), Vector3(1, 0, 0));
  const Vector6 VK = ShiftVelocity(V, Vector3(0.5, 0, 0));
  EXPECT_NEAR((Linear(VK) - Vector3(1, 1, 0)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace kpam2
