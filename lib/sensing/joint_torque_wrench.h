// The wrist wrench estimated from joint torque sensors instead of a wrist force/torque sensor (the
// paper's robot has "wrist-mounted force/torque sensors or joint torque sensors", Sec. II-C).
// Joint torque sensors on the gear outputs read the link-side torques τ; the arm's model (without
// the unknown payload) explains M(q) q̈ + g(q) of them, and the residual is what the payload and
// every contact do to the arm, mapped to the sensor frame S through the chain's Jacobian:
//   F_ext = −(J_S J_Sᵀ)⁻¹ J_S (τ − M q̈ − g),   F_S_S ≈ F_ext + the modelled tool side's weight,
// what a wrist sensor would read. Its errors are a real robot's: velocity-product (Coriolis)
// terms are not modelled, q̈ comes from differenced velocities, the modelled gripper's inertial
// wrench (−m·a, in a wrist sensor's reading) is left out, contacts on the arm's links and a joint
// at its limit stop are read as wrenches at the wrist, and the torque sensors' noise enters
// through (J_S J_Sᵀ)⁻¹ J_S.
#pragma once

#include <vector>

#include "common/notation.h"

namespace kpam2 {

class RobotModel;

// F_S_S ([τ; f] the tool side exerts on the sensor, at S, in S) from the sensed joint torques
// `tau` and accelerations `qdd` (per q index) at the poses X_WL of `model` (the arm and gripper as
// the controller knows them, no payload). `sensor_link`: the link whose frame is S.
Vector6 EstimateSensorWrenchFromJointTorques(const RobotModel& model, const std::vector<Isometry3>& X_WL,
                                             const VectorX& qdd, const VectorX& tau, int sensor_link,
                                             const Vector3& gravity_W);

}  // namespace kpam2
