// Torque joint control, the paper's eq. (2): τ = J_pᵀ F_p + g(q), with g from the robot model
// (attached objects included), plus a joint damping term −D q̇ that is zero at rest. For
// KeypointCommand::kImpedance, F_p comes from a task-space impedance law at the keypoint.
#pragma once

#include "control/joint_controller.h"

namespace kpam2 {

struct TorqueControllerParams {
  Vector3 gravity_W{0, 0, -9.81};          // m/s², must match the world
  double joint_damping_Nms = 1.0;          // D in −D q̇ (N·m·s/rad), keeps free directions quiet
  // Impedance gains at the keypoint, in the world frame axes.
  Vector3 rotational_stiffness_Nm_per_rad{50, 50, 50};
  Vector3 translational_stiffness_N_per_m{3000, 3000, 3000};
  Vector3 rotational_damping_Nms{3, 3, 3};
  Vector3 translational_damping_Ns_per_m{120, 120, 120};
};

// Free-function core of eq. (2): τ = Jᵀ F + g (all joints of `model`, size num_positions).
VectorX CalcJointTorques(const Matrix6X& J_WK_W, const Vector6& F_K_W, const VectorX& g);

// The impedance wrench F_K_W at the keypoint: K (X_ref ⊖ X) + D (V_ref − V) + F_ff.
Vector6 CalcImpedanceWrench(const TorqueControllerParams& params, const Isometry3& X_WK, const Vector6& V_WK_W,
                            const KeypointCommand& command);

class TorqueController final : public JointController {
 public:
  explicit TorqueController(TorqueControllerParams params = {}) : params_(params) {}
  // Accepts kWrench and kImpedance. Output mode kTorque for the chain joints.
  JointCommand Calc(const RobotModel& model, const RobotState& state, const AttachedFrame& K,
                    const KeypointCommand& command, double dt_s) const override;
  const TorqueControllerParams& params() const { return params_; }

 private:
  TorqueControllerParams params_;
};

}  // namespace kpam2
