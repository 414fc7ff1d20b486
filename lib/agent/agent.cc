#include "agent/agent.h"

#include "sensing/wrench.h"

namespace kpam2 {

Vector6 ReExpressWrench(const Matrix3& R_NK, const Vector6& F_K_K) { return ReExpress(R_NK, F_K_K); }

KeypointCommand ImpedanceCommand(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                                 const Vector6& damping, const Vector6& V_ref) {
  KeypointCommand c;
  c.type = KeypointCommand::Type::kImpedance;
  c.X_WK_ref = X_NK_ref;
  c.V_WK_W = V_ref;
  c.F_K_W = F_ff;
  c.stiffness = stiffness;
  c.damping = damping;
  c.R_W_gains = Matrix3::Identity();  // gains along N's axes
  return c;
}

KeypointCommand ToWorld(const Isometry3& X_WN, const KeypointCommand& c) {
  KeypointCommand out = c;
  out.V_WK_W = ReExpress(X_WN.linear(), c.V_WK_W);
  out.F_K_W = ReExpress(X_WN.linear(), c.F_K_W);
  out.X_WK_ref = X_WN * c.X_WK_ref;
  out.R_W_gains = X_WN.linear() * c.R_W_gains;
  return out;
}

}  // namespace kpam2
