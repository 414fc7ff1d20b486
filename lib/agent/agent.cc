#include "agent/agent.h"

#include "sensing/wrench.h"

namespace kpam2 {

Vector6 ReExpressWrench(const Matrix3& R_NK, const Vector6& F_K_K) { return ReExpress(R_NK, F_K_K); }

KeypointCommand ToWorld(const Isometry3& X_WN, const KeypointCommand& c) {
  KeypointCommand out = c;
  out.V_WK_W = ReExpress(X_WN.linear(), c.V_WK_W);
  out.F_K_W = ReExpress(X_WN.linear(), c.F_K_W);
  out.X_WK_ref = X_WN * c.X_WK_ref;
  out.R_W_gains = X_WN.linear() * c.R_W_gains;
  return out;
}

}  // namespace kpam2
