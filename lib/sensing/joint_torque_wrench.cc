#include "sensing/joint_torque_wrench.h"

#include "robot/kinematics.h"
#include "robot/robot_model.h"

namespace kpam2 {

Vector6 EstimateSensorWrenchFromJointTorques(const RobotModel& model, const std::vector<Isometry3>& X_WL,
                                             const VectorX& qdd, const VectorX& tau, int sensor_link,
                                             const Vector3& gravity_W) {
  const Isometry3& X_WS = X_WL[sensor_link];
  const std::vector<int> chain = model.ChainPositions(sensor_link);
  const MatrixX M = CalcMassMatrix(model, X_WL, 0.0);  // link side: the rotors are behind the sensors
  const VectorX g = CalcGravityCompensation(model, X_WL, gravity_W);
  const Matrix6X J = CalcFrameJacobian(model, X_WL, sensor_link, Vector3::Zero(), Matrix3::Identity());
  const VectorX r = tau - M * qdd - g;
  const int n = static_cast<int>(chain.size());
  Matrix6X J_c(6, n);
  VectorX r_c(n);
  for (int k = 0; k < n; ++k) {
    J_c.col(k) = J.col(chain[k]);
    r_c[k] = r[chain[k]];
  }
  // Least squares over the chain's joints (7 for 6 wrench components), regularised near a
  // singularity. τ = Jᵀ F for a wrench F applied at S, so the residual −Jᵀ F_ext gives F_ext.
  const Matrix6 JJt = J_c * J_c.transpose() + 1e-9 * Matrix6::Identity();
  const Vector6 F_ext_W = -JJt.ldlt().solve(J_c * r_c);
  // The modelled tool side (gripper links below S): its weight, at S.
  Vector3 f_tool_W = Vector3::Zero(), tau_tool_W = Vector3::Zero();
  for (size_t i = 0; i < model.links().size(); ++i) {
    if (!model.IsInSubtree(static_cast<int>(i), sensor_link)) continue;
    const Link& l = model.links()[i];
    if (l.inertia.mass <= 0) continue;
    const Vector3 w = l.inertia.mass * gravity_W;
    f_tool_W += w;
    tau_tool_W += (X_WL[i] * l.inertia.p_LCm - X_WS.translation()).cross(w);
  }
  const Matrix3 R_SW = X_WS.linear().transpose();
  return Spatial(R_SW * (Angular(F_ext_W) + tau_tool_W), R_SW * (Linear(F_ext_W) + f_tool_W));
}

}  // namespace kpam2
