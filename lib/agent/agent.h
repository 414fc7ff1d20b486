// The paper's second interface (Fig. 5, Sec. II-B, II-D): an agent maps oriented keypoints and
// the wrench at a keypoint, all expressed in the nominal frame N, to a keypoint twist or wrench
// in N. The runner re-expresses inputs from W to N and outputs from N back to W, so a rigid
// re-placement of the task is transparent to the agent.
#pragma once

#include <string>
#include <vector>

#include "common/notation.h"
#include "control/joint_controller.h"

namespace kpam2 {

struct AgentInput {
  double time_s = 0;
  double dt_s = 1e-3;                         // control period
  std::vector<OrientedKeypoint> keypoints_N;  // X_NK of each perceived keypoint
  Vector6 F_K_K = Vector6::Zero();            // wrench at the primary keypoint, in K
  // Also measured, for agents that want them (the paper's agents do not): the raw wrist reading
  // [τ; f] at the sensor frame S, in S, and the arm's joint positions and velocities.
  Vector6 F_S_S = Vector6::Zero();
  VectorX q, v;
};

struct AgentOutput {
  KeypointCommand command_N;  // twist/wrench (and impedance reference) expressed in N
  bool done = false;          // the agent considers the task finished
  bool give_up = false;       // the agent stops: the trial ends now, scored from where things are
  std::string phase;          // for logs: the agent's current phase
};

class Agent {
 public:
  virtual ~Agent() = default;
  // Called once per control step. Agents are per-trial objects and may keep phase state.
  virtual AgentOutput Step(const AgentInput& input) = 0;
};

// Re-expresses a wrench given in K (F_K_K, at K) in N's axes (still at K): R_NK applied.
Vector6 ReExpressWrench(const Matrix3& R_NK, const Vector6& F_K_K);

// An impedance command in N: reference pose, reference velocity, feed-forward wrench and per-axis
// gains along N's axes (what the agents' phases emit).
KeypointCommand ImpedanceCommand(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                                 const Vector6& damping, const Vector6& V_ref = Vector6::Zero());

// Re-expresses an agent's command from N to W given X_WN.
KeypointCommand ToWorld(const Isometry3& X_WN, const KeypointCommand& command_N);

}  // namespace kpam2
