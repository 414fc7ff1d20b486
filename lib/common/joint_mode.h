#pragma once

namespace kpam2 {

// How a moving joint is driven during a step (shared by the controllers and the simulator).
enum class JointMode {
  kVelocity,  // command = desired joint velocity (rad/s or m/s); a motor limited by the effort limit
  kTorque,    // command = joint torque/force (N·m or N), clamped to the effort limit; motor off
  kPosition,  // command = desired joint position (rad or m); a velocity motor tracking it
};

}  // namespace kpam2
