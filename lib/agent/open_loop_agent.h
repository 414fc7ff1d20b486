// The open-loop baseline (paper Sec. III-B): the same perceived keypoints and the same keypoint
// trajectory — align above the perceived hole, descend along its axis to the target depth — played
// through the same impedance controller with the same gains, with no force feedback at all. Like
// kPAM's pick-and-place policy, it trusts perception.
#pragma once

#include "agent/agent.h"

namespace kpam2 {

struct OpenLoopAgentParams {
  double align_time_s = 0.5;            // move K upright over the perceived centre
  double descend_speed_mps = 0.01;
  double target_depth_m = 0.024;        // same target as the closed-loop agent
  double settle_s = 0.5;                // hold at the end of the trajectory, then done
  double stiff_rot = 50, stiff_trans = 3000;
  double damp_rot = 3, damp_trans = 120;
};

class OpenLoopAgent final : public Agent {
 public:
  explicit OpenLoopAgent(OpenLoopAgentParams params = {}) : p_(params) {}
  // Reads only the time and, at its first call, the start pose of K: never the wrench.
  AgentOutput Step(const AgentInput& input) override;

 private:
  OpenLoopAgentParams p_;
  bool started_ = false;
  double t0_ = 0;
  Isometry3 X_NK_start_ = Isometry3::Identity();
};

}  // namespace kpam2
