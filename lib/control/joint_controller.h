// The paper's third interface (Fig. 5, Sec. II-E): a joint-space controller maps a keypoint
// command — a desired twist V_WK or wrench F_K of an oriented keypoint K rigidly attached to the
// robot (the grasped object is part of the robot) — to joint commands.
#pragma once

#include <vector>

#include "common/joint_mode.h"
#include "common/notation.h"
#include "robot/robot_model.h"

namespace kpam2 {

// A frame K rigidly attached to robot link `link` at X_LK (for a keypoint on a grasped object,
// link = the gripper tool link and X_LK = X_GK).
struct AttachedFrame {
  int link = -1;
  Isometry3 X_LK = Isometry3::Identity();
};

// What the agent asks of the keypoint, expressed in the world frame W (the agent works in the
// nominal frame N; the caller re-expresses with X_WN before calling the controller).
struct KeypointCommand {
  enum class Type {
    kTwist,      // track V_WK_W
    kWrench,     // apply F_K_W
    kImpedance,  // F = K·(X_WK_ref ⊖ X_WK) + D·(V_WK_W − V_WK) + F_K_W (task-space impedance)
  };
  Type type = Type::kTwist;
  Vector6 V_WK_W = Vector6::Zero();  // desired [ω; v] of K (rad/s, m/s); kImpedance: reference velocity
  Vector6 F_K_W = Vector6::Zero();   // [τ; f] applied by K on the world, at K (N·m, N); kImpedance: feedforward
  Isometry3 X_WK_ref = Isometry3::Identity();  // kImpedance: reference pose of K
  // kImpedance gains, diagonal in the frame whose orientation in W is R_W_gains:
  // [rotational (N·m/rad); translational (N/m)] stiffness and [N·m·s/rad; N·s/m] damping.
  // A negative entry takes the controller's default for that axis.
  Vector6 stiffness = Vector6::Constant(-1);
  Vector6 damping = Vector6::Constant(-1);
  Matrix3 R_W_gains = Matrix3::Identity();
};

// The robot's measured state with the link poses from CalcLinkPoses for that q.
struct RobotState {
  VectorX q;
  VectorX v;
  std::vector<Isometry3> X_WL;
};

// Commands for a subset of the robot's joints (q indices `joints`), all in one mode.
struct JointCommand {
  JointMode mode = JointMode::kVelocity;
  std::vector<int> joints;
  VectorX values;  // same order as joints
};

class JointController {
 public:
  virtual ~JointController() = default;
  // Computes the command for the joints on the path root → K. Pure given its inputs and the
  // controller's parameters; `dt_s` is the control period.
  virtual JointCommand Calc(const RobotModel& model, const RobotState& state, const AttachedFrame& K,
                            const KeypointCommand& command, double dt_s) const = 0;
};

}  // namespace kpam2
