#include "control/torque_controller.h"

#include <stdexcept>

#include "robot/kinematics.h"
#include "sensing/wrench.h"

namespace kpam2 {

VectorX CalcJointTorques(const Matrix6X& J_WK_W, const Vector6& F_K_W, const VectorX& g) {
  return J_WK_W.transpose() * F_K_W + g;
}

Vector6 CalcImpedanceWrench(const TorqueControllerParams& p, const Isometry3& X_WK, const Vector6& V_WK_W,
                            const KeypointCommand& command) {
  Vector6 K, D;
  K << p.rotational_stiffness_Nm_per_rad, p.translational_stiffness_N_per_m;
  D << p.rotational_damping_Nms, p.translational_damping_Ns_per_m;
  for (int i = 0; i < 6; ++i) {
    if (command.stiffness[i] >= 0) K[i] = command.stiffness[i];
    if (command.damping[i] >= 0) D[i] = command.damping[i];
  }
  // Errors expressed in the gains frame Γ, where K and D are diagonal.
  const Matrix3& R_WG = command.R_W_gains;
  const Vector3 rot_err = R_WG.transpose() * RotationToAxisAngle(command.X_WK_ref.linear() * X_WK.linear().transpose());
  const Vector3 pos_err = R_WG.transpose() * (command.X_WK_ref.translation() - X_WK.translation());
  const Vector6 dV = ReExpress(R_WG.transpose(), command.V_WK_W - V_WK_W);
  const Vector3 tau = K.head<3>().cwiseProduct(rot_err) + D.head<3>().cwiseProduct(Angular(dV));
  const Vector3 f = K.tail<3>().cwiseProduct(pos_err) + D.tail<3>().cwiseProduct(Linear(dV));
  return Spatial(R_WG * tau, R_WG * f) + command.F_K_W;
}

JointCommand TorqueController::Calc(const RobotModel& model, const RobotState& state, const AttachedFrame& K,
                                    const KeypointCommand& command, double dt_s) const {
  const Matrix6X J = CalcFrameJacobian(model, state.X_WL, K.link, K.X_LK.translation(), Matrix3::Identity());
  Vector6 F = command.F_K_W;
  if (command.type == KeypointCommand::Type::kImpedance) {
    const Isometry3 X_WK = state.X_WL[K.link] * K.X_LK;
    F = CalcImpedanceWrench(params_, X_WK, J * state.v, command);
  } else if (command.type != KeypointCommand::Type::kWrench) {
    throw std::invalid_argument("TorqueController accepts keypoint wrenches or impedance commands");
  }
  const VectorX g = CalcGravityCompensation(model, state.X_WL, params_.gravity_W);
  const VectorX tau = CalcJointTorques(J, F, g) - params_.joint_damping_Nms * state.v;
  JointCommand out;
  out.mode = JointMode::kTorque;
  out.joints = model.ChainPositions(K.link);
  out.values.resize(out.joints.size());
  for (size_t k = 0; k < out.joints.size(); ++k) out.values[k] = tau[out.joints[k]];
  return out;
}

}  // namespace kpam2
