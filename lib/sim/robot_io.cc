#include "sim/robot_io.h"

#include "robot/kinematics.h"

namespace kpam2::sim {

RobotState MeasureRobotState(const World& world) {
  RobotState s;
  s.q = world.q();
  s.v = world.v();
  s.X_WL = CalcLinkPoses(world.robot(), world.X_WB(), s.q);
  return s;
}

void ApplyJointCommand(World& world, const JointCommand& command, const VectorX& hold_q) {
  std::vector<JointMode> modes(world.robot().num_positions(), JointMode::kPosition);
  VectorX values = hold_q;
  for (size_t k = 0; k < command.joints.size(); ++k) {
    modes[command.joints[k]] = command.mode;
    values[command.joints[k]] = command.values[k];
  }
  world.SetJointModes(modes);
  world.SetJointCommand(values);
}

}  // namespace kpam2::sim
