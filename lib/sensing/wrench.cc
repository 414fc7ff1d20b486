#include "sensing/wrench.h"

namespace kpam2 {

Vector6 ShiftWrenchToFrame(const Isometry3& X_SK, const Vector6& F_S_S) {
  const Matrix3 R_KS = X_SK.linear().transpose();
  const Vector3 f_S = Linear(F_S_S);
  const Vector3 p_KS_S = -X_SK.translation();
  const Vector3 tau_K_S = Angular(F_S_S) + p_KS_S.cross(f_S);
  return Spatial(R_KS * tau_K_S, R_KS * f_S);
}

Vector6 ReExpress(const Matrix3& R_AB, const Vector6& s_B) {
  return Spatial(R_AB * Angular(s_B), R_AB * Linear(s_B));
}

Vector6 ShiftVelocity(const Vector6& V_WG_W, const Vector3& p_GK_W) {
  return Spatial(Angular(V_WG_W), Linear(V_WG_W) + Angular(V_WG_W).cross(p_GK_W));
}

Vector3 RotationToAxisAngle(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace kpam2
