// Closed-loop keypoint agent for LEGO stacking (paper Fig. 1 c, Table I row 3).
//
// Input: brick_bottom K in the nominal frame N (N = the perceived stud_target: z up, on the plate's
// top surface; K's z points down out of the brick, so "level" is R_NK = Rx(π)) and the wrist wrench
// re-expressed at K. Output: keypoint impedance commands in N (eq. 2).
//
// Strategy, from what the wrench at K says: descend level onto the studs until the contact force
// rises; press lightly, compliant across and in yaw, so that a brick within the studs' lead-in
// slides onto the grid and drops; if it does not drop, it is resting on the stud tops: search an
// outward spiral about the perceived target under a light down force until K drops by more than
// the lead-in; then press the brick home with a regulated force, compliant across and in rotation
// (the studs align it), until it stops going down. The search never goes beyond half a pitch, so
// that a brick is not pushed onto the neighbouring studs.
#pragma once

#include <deque>
#include <utility>

#include "agent/agent.h"

namespace kpam2 {

struct LegoAgentParams {
  double tare_s = 0.15;                  // averaging time for the wrench tare (s)
  double level_time_s = 0.4;             // level the brick over the perceived target (s)
  double approach_speed_mps = 0.020;     // far from the studs (m/s)
  double contact_speed_mps = 0.004;      // within slow_zone above the stud tops (m/s)
  double stud_height_m = 0.0017;         // the category's stud height: where the stud tops are (m)
  double slow_zone_m = 0.004;
  double contact_force_N = 2.0;          // contact detection (N)
  double max_free_depth_m = 0.003;       // K this far below the perceived plate without contact: in (m)
  double test_force_N = 4.0;             // down force while testing whether it drops (N)
  double test_time_s = 0.30;
  double low_contact_m = 0.0007;         // first contact this far below the perceived stud tops: it may
                                         // be in already (a search would drag it), so nudge it first: …
  double nudge_m = 0.0010;               // … sideways: on the stud tops it slides, …
  double nudge_time_s = 0.15;            // … engaged (or seated already) it cannot (m, s)
  double nudge_moved_m = 0.00025;        // moved less than this: engaged
  double drop_m = 0.0007;                // K this far below the first contact: engaged (m)
  double dip_m = 0.00015;                // … this far while searching: on the lead-ins, let it settle (m)
  double settle_time_s = 0.8;            // settling: soft across, the lead-ins centre it (s) …
  double settle_yaw_rad = 1.0 * M_PI / 180;  // … while the yaw sweeps this far either way (rad) …
  double settle_yaw_hz = 2.0;            // … at this rate (Hz) …
  double settle_yaw_stiffness = 2.0;     // … with this stiffness (N·m/rad)
  double settle_every_s = 0.3;           // search time between settles (s)
  double search_force_N = 2.5;           // down force while searching (N)
  double search_pitch_m = 0.0006;        // spiral: radius grows this much per turn (m)
  double search_speed_mps = 0.008;       // spiral: speed along the path (m/s)
  double search_radius_m = 0.0036;       // spiral: outermost radius, below half a pitch (m)
  double search_stiffness = 3000;        // lateral stiffness about the spiral point (N/m)
  double press_force_N = 10.0;           // pressing home (N)
  double press_lateral_stiffness = 300;  // lateral stiffness about where it engaged while pressing (N/m)
  double press_tilt_stiffness = 0.5;     // while pressing: a narrow brick levels itself (N·m/rad)
  double press_yaw_stiffness = 0.3;      // while pressing (N·m/rad)
  double press_damp_rot = 0.3;           // while pressing (N·m·s/rad)
  double stall_window_s = 0.3;           // pressed home: K moved less than stall_distance over this
  double stall_distance_m = 0.00005;
  double press_sweep_after_s = 0.2;      // pressing: the yaw sweep (settle_*) starts after this (s)
  double press_max_s = 2.5;              // stop pressing after this long (s)
  double force_axis_damping = 150;       // along N z under force control (N·s/m)
  double soft_trans = 300;               // lateral stiffness while testing (N/m)
  double soft_tilt = 0.5;                // tilt stiffness on the studs: the brick lies flat on them (N·m/rad)
  double soft_damp_rot = 0.3;            // rotational damping on the studs (N·m·s/rad)
  double soft_yaw = 0.3;                 // yaw stiffness while testing (N·m/rad)
  double search_yaw = 5.0;               // yaw stiffness while searching: slides do not turn it (N·m/rad)
  double stiff_rot = 50, stiff_trans = 3000;
  double damp_rot = 3, damp_trans = 120;
};

class LegoAgent final : public Agent {
 public:
  explicit LegoAgent(LegoAgentParams params = {}) : p_(params) {}
  AgentOutput Step(const AgentInput& input) override;

  enum class Phase { kTare, kLevel, kDescend, kTest, kSearch, kPress, kDone };
  static const char* ToString(Phase phase);
  Phase phase() const { return phase_; }

 private:
  AgentOutput Command(const Isometry3& X_ref, const Vector6& F_ff, const Vector6& stiffness, const Vector6& damping,
                      const Vector6& V_ref = Vector6::Zero()) const;
  void Enter(Phase phase, double t, const Isometry3& X_NK);
  bool Stalled(double t, const Vector3& p);

  LegoAgentParams p_;
  Phase phase_ = Phase::kTare;
  bool started_ = false;
  double phase_start_s_ = 0;
  int tare_samples_ = 0;
  Vector3 f_rest_N_ = Vector3::Zero();
  Isometry3 X_NK_start_ = Isometry3::Identity();
  Isometry3 X_ref_ = Isometry3::Identity();
  double contact_z_m_ = 0;     // K's height at the first contact
  double spiral_angle_ = 0;    // rad along the search spiral
  double searched_s_ = 0;      // search time since the last settle
  bool settling_ = false;      // kTest entered from the search (returns to it)
  Vector3 before_nudge_N_ = Vector3::Zero();
  Vector3 anchor_N_ = Vector3::Zero();         // the spiral's centre, or where it settles / presses
  Vector3 spiral_anchor_N_ = Vector3::Zero();  // the spiral's centre while settling
  std::deque<std::pair<double, Vector3>> track_;
};

}  // namespace kpam2
