// Velocity joint control, the paper's eq. (1): q̇ = argmin ‖J_p q̇ − v_p‖² + λ²‖q̇‖² (damped least
// squares, the damping fading in near singularities only), with joint velocity limits and position
// limits (as velocity bounds over a short horizon) enforced by saturating joints and re-solving
// with the rest.
#pragma once

#include "control/joint_controller.h"

namespace kpam2 {

struct VelocityControllerParams {
  double damping = 0.02;               // λ of the DLS regulariser (m/s per rad/s scale)
  double position_margin_rad = 0.03;   // keep this far from position limits
  double limit_horizon_s = 0.05;       // a joint may close its distance to a limit over this time
};

// Free-function core. J: 6 × n (rows [ω; v]); bounds per column. Returns q̇ (n) with
// lo ≤ q̇ ≤ hi, minimising ‖J q̇ − V‖² + λ²‖q̇‖² over the unsaturated joints.
VectorX SolveBoundedDls(const Matrix6X& J, const Vector6& V, double lambda, const VectorX& lo, const VectorX& hi);

class VelocityController final : public JointController {
 public:
  explicit VelocityController(VelocityControllerParams params = {}) : params_(params) {}
  // Only KeypointCommand::Type::kTwist is accepted. Output mode kVelocity.
  JointCommand Calc(const RobotModel& model, const RobotState& state, const AttachedFrame& K,
                    const KeypointCommand& command, double dt_s) const override;
  const VelocityControllerParams& params() const { return params_; }

 private:
  VelocityControllerParams params_;
};

}  // namespace kpam2
