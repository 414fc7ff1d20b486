// Reading the simulated robot's state and applying a joint controller's command to it: the glue
// between the paper's joint-space controllers (lib/control/) and the simulator.
#pragma once

#include "control/joint_controller.h"
#include "sim/world.h"

namespace kpam2::sim {

// q, v from the simulator and the link poses from forward kinematics of world.robot().
RobotState MeasureRobotState(const World& world);

// Drives the controller's joints as commanded and holds every other moving joint at its entry
// of `hold_q` (position mode) — e.g. the gripper fingers.
void ApplyJointCommand(World& world, const JointCommand& command, const VectorX& hold_q);

}  // namespace kpam2::sim
