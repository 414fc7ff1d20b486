// Closed-loop keypoint agent for peg-hole insertion (paper Sec. II-A, Table I row 2).
//
// Input: the peg_end keypoint K in the nominal frame N (N = the perceived hole_top: z up, out of
// the hole; K's z points out of the peg tip, so "upright" is R_NK = Rx(π)) and the wrist wrench
// re-expressed at K (Sec. II-C). Output: a keypoint impedance command in N — a reference pose,
// reference velocity, feed-forward wrench and per-axis gains — mapped to joint torques by eq. (2).
//
// Strategy (force/torque feedback, no knowledge of the peg's shape or size):
//  1. tare   — average the wrench at K while still, so gravity and sensor bias drop out;
//  2. tilt   — tilt the peg by `tilt` about N's (1,−1,0) axis so one rim point leads, and move K
//              `back_off` behind the perceived centre, opposite the leading point;
//  3. descend — lower K until the contact force exceeds `contact_force` (the lip or the lead point
//              on a wall);
//  4. slide  — keep a regulated down force, move towards the leading side until the walls push back
//              with `wall_force` (the lead point is in the hole, against the far walls);
//  5. rotate — straighten about the contact with a rotational admittance, pushing down and towards
//              the walls under force control;
//  6. insert — regulated down force with lateral compliance and low rotational stiffness; when the
//              depth stops increasing, wiggle; done at the target depth or when the floor stops it.
// Every force limit is kept well below the scenario's force limit.
#pragma once

#include <utility>
#include <vector>

#include "agent/agent.h"

namespace kpam2 {

struct InsertionAgentParams {
  double tare_s = 0.15;                 // averaging time for the wrench tare (s)
  double tilt_rad = 4.0 * M_PI / 180;   // lead tilt
  double tilt_time_s = 0.4;
  double back_off_m = 0.006;            // K placed this far behind the perceived centre
  double approach_speed_mps = 0.015;   // far from the perceived surface
  double contact_speed_mps = 0.003;     // within slow_zone of it: a gentle first contact
  double slow_zone_m = 0.008;
  double contact_force_N = 2.5;         // contact detection threshold (tared, along N z or total)
  double press_force_N = 3.0;           // down force while sliding and rotating
  double lateral_push_N = 4.0;          // towards the lead side while sliding and rotating
  double slide_damping = 400;           // N·s/m laterally while sliding: free speed push/damping
  double stall_window_s = 0.25;         // the slide ends when K moved less than stall_distance
  double stall_distance_m = 0.0002;     //     over this window: the lead point sits in the walls
  double slide_max_m = 0.020;           // give up sliding after this distance
  double rotate_rate_rad_s = 3.0 * M_PI / 180;
  double insert_force_N = 8.0;          // down force while inserting
  double target_depth_m = 0.024;        // stop when K is this far below the perceived hole top …
  double stall_time_s = 0.8;            // … or the depth has not grown by stall_progress over this
  double stall_progress_m = 0.0005;
  double wiggle_rad = 0.5 * M_PI / 180;      // tilt circle while stalled
  double wiggle_hz = 2.0;
  double wiggle_yaw_rad = 2.5 * M_PI / 180;  // slow yaw sweep about the hole axis while stalled
  double wiggle_yaw_hz = 0.4;
  double wiggle_yaw_stiffness = 20.0;
  double wiggle_force_N = 3.0;               // lighter push while wiggling: less friction
  double floor_time_s = 1.5;            // stalled this long with wiggling: the floor; done
  // Stiffness and damping used in each phase (rotational N·m/rad, translational N/m).
  double stiff_rot = 50, stiff_trans = 3000;
  double damp_rot = 3, damp_trans = 120;
  double soft_rot = 3.0, force_axis_damping = 150;
  double yaw_stiffness = 5.0;           // about the hole axis once in contact
  double anchor_trans = 1000;           // lateral stiffness while inserting (keeps K over the hole) …
  double release_time_s = 0.3;          // first, with a light down force, pull away from the walls
  double release_force_N = 1.0;         //     the slide pressed it into, so its faces leave the lip's
  double release_down_N = 1.0;          //     edge; the anchor is taken after that
};

class InsertionAgent final : public Agent {
 public:
  explicit InsertionAgent(InsertionAgentParams params = {}) : p_(params) {}
  AgentOutput Step(const AgentInput& input) override;

  enum class Phase { kTare, kTilt, kDescend, kSlide, kRotate, kInsert, kDone };
  Phase phase() const { return phase_; }
  static const char* ToString(Phase phase);

 private:
  AgentOutput Command(const Isometry3& X_NK_ref, const Vector6& V_ref, const Vector6& F_ff, const Vector6& stiffness,
                      const Vector6& damping) const;
  void Enter(Phase phase, double t, const Isometry3& X_NK);

  InsertionAgentParams p_;
  Phase phase_ = Phase::kTare;
  double phase_start_s_ = 0;
  Isometry3 X_NK_start_ = Isometry3::Identity();   // K when the phase began
  Isometry3 X_NK_ref_ = Isometry3::Identity();     // the reference pose being moved
  Vector6 F_tare_N_ = Vector6::Zero();
  int tare_samples_ = 0;
  double best_depth_m_ = 0;
  double best_depth_time_s_ = 0;
  double stall_since_s_ = -1;
  double tilt_now_rad_ = 0;
  std::vector<std::pair<double, Vector3>> slide_track_;  // (time, K) while sliding
  Vector3 anchor_N_ = Vector3::Zero();
  bool started_ = false;
};

}  // namespace kpam2
