// Closed-loop keypoint agent for peg-hole insertion (paper Sec. II-A, Table I row 2).
//
// Input: the peg_end keypoint K in the nominal frame N (N = the perceived hole_top: z up, out of
// the hole; K's z points out of the peg tip, so "upright" is R_NK = Rx(π)) and the wrist wrench
// re-expressed at K (Sec. II-C). Output: a keypoint impedance command in N — a reference pose,
// reference velocity, feed-forward wrench and per-axis gains — mapped to joint torques by eq. (2).
//
// Strategy, from what the wrench at K says (the paper's tilt-and-slide insertion): tare the
// wrench (upright, then tilted, which identifies the held object's centre of mass); tilt by
// tilt_rad so that the rim leads and back off behind the perceived hole centre; descend until the
// contact force rises; slide towards the lead side under a light down force until the rim drops
// into the opening and stops against the far wall (the seat; a slide that crossed the opening
// without stopping takes the seat where it dipped deepest); lift and re-seat there, and if the
// rim did not drop, probe around the seat (shifted across, turned about the hole axis); then
// straighten about the leading contact, the orientation yielding to the contact torque
// (admittance), and push in with a regulated force, laterally anchored, wiggling while it stalls.
// Straightening where no probe dropped in holds the place instead of pushing towards the lead.
#pragma once

#include <deque>
#include <utility>
#include <vector>

#include "agent/agent.h"

namespace kpam2 {

struct InsertionAgentParams {
  double tare_s = 0.15;                 // averaging time for each wrench tare (s)
  double settle_s = 0.1;                // wait after the tilt before the second tare (s)
  double tilt_rad = 4.0 * M_PI / 180;   // lead tilt (rad)
  double tilt_time_s = 0.4;             // time to tilt and back off (s)
  double back_off_m = 0.006;            // K placed this far behind the perceived centre (m)
  double approach_speed_mps = 0.030;    // far from the perceived surface (m/s)
  double contact_speed_mps = 0.004;     // within slow_zone of it: a gentle first contact (m/s)
  double slow_zone_m = 0.005;           // (m)
  double contact_force_N = 2.5;         // contact detection threshold (N)
  double max_free_depth_m = 0.012;      // descended this far below the top without contact: in (m)
  double press_force_N = 3.0;           // down force while sliding and rotating (N)
  double lateral_push_N = 4.0;          // towards the lead side while sliding and rotating (N)
  double slide_damping = 400;           // lateral damping while sliding and rotating (N·s/m)
  double slide_yaw_stiffness = 5.0;     // about the hole axis while sliding (N·m/rad)
  double stall_window_s = 0.25;         // the slide ends when K moved less than stall_distance
  double stall_distance_m = 0.0002;     //     over this window (s, m)
  double slide_max_m = 0.020;           // give up sliding after this distance (m)
  // A first slide that gave up (it crossed the opening without stopping at a wall) re-seats where
  // K dipped deepest below the straight line through its path, if by at least this; else where
  // it began (m). 0: where it began.
  double dip_seat_m = 0;
  double entry_drop_m = 0.0006;         // rim this far below the first contact: the tilted peg is in (m)
  double lift_m = 0.001;                // probes lift off this much, clearing every contact (m)
  double lift_time_s = 0.3;             // time to lift and move to the next probe (s)
  double probe_step_m = 0.0005;         // probes shift across the lead direction by multiples of this (m)
  double probe_yaw_step_rad = 1.5 * M_PI / 180;  // … and turn about the hole axis by multiples of this (rad)
  double probe_rounds = 2;              // rounds of four probes (±shift, ±turn) after the re-seat
  double probe_back_m = 0.001;          // probes land this far behind the seat, then slide (m)
  double probe_slide_max_m = 0.004;     // a probe's slide longer than this: on the lip (m)
  double rotate_rate_rad_s = 3.0 * M_PI / 180;  // straightening rate (rad/s)
  double overshoot_rad = 3.0 * M_PI / 180;      // straighten past the perceived upright by up to this (rad)
  double rotate_stiffness = 50;         // about the tilt axis while straightening (N·m/rad)
  double side_stiffness = 50.0;         // about the lead axis while straightening (N·m/rad)
  double rotate_yaw_stiffness = 0.1;    // about the hole axis while straightening (N·m/rad)
  double rotate_lateral_N = 4.0;        // towards the lead side while straightening (N)
  double rotate_press_N = 3.0;          // down force while straightening (N)
  double adm_stiffness = 10.0;          // rotational stiffness about the admitted orientation (N·m/rad)
  double adm_gain_tilt = 1.0;           // admittance: tilt rate per contact torque (rad/(N·m·s))
  double adm_gain_yaw = 1.0;            // admittance: yaw rate per contact torque (rad/(N·m·s))
  double adm_deadband_Nm = 0.005;       // contact torque ignored below this (N·m)
  double adm_max_dev_rad = 6.0 * M_PI / 180;  // admitted orientation within this of upright (rad)
  double torque_filter_s = 0.02;        // low-pass time constant of the contact torque (s)
  double entry_depth_m = 0.002;         // K this far below where straightening began: entered (m)
  double insert_force_N = 8.0;          // down force while inserting (N)
  double insert_damping = 400;          // along N z while inserting: push / this = free speed (N·s/m)
  double insert_lateral_N = 0.0;        // towards the lead side while shallow (N) …
  double lateral_depth_m = 0.004;       //     … shallower than this (m)
  double target_depth_m = 0.024;        // done when K is this far below the perceived top (m)
  double stall_time_s = 0.8;            // stalled: depth not grown by stall_progress over this (s, m)
  double stall_progress_m = 0.0005;
  double wiggle_rad = 0.5 * M_PI / 180;      // tilt circle while stalled (rad)
  double wiggle_hz = 2.0;                    // (Hz)
  double wiggle_yaw_rad = 3.0 * M_PI / 180;  // yaw sweep about the hole axis while stalled (rad)
  double wiggle_yaw_hz = 0.4;                // (Hz)
  double wiggle_ramp_s = 2.0;                // the sweep's amplitude grows over this (s)
  double wiggle_stiffness = 5.0;             // tilt stiffness while wiggling (N·m/rad)
  double wiggle_yaw_stiffness = 20.0;        // yaw stiffness while sweeping (N·m/rad)
  double wiggle_force_N = 3.0;               // lighter push while wiggling (N)
  double floor_time_s = 1.5;            // stalled this long deeper than floor_min_depth: done (s)
  double floor_min_depth_m = 0.020;     // (m)
  // Stiffness and damping (rotational N·m/rad, N·m·s/rad; translational N/m, N·s/m).
  double stiff_rot = 50, stiff_trans = 3000;
  double damp_rot = 3, damp_trans = 120;
  double soft_rot = 0.5;                // tilt stiffness while inserting (N·m/rad)
  double soft_damp_rot = 1.0;           // rotational damping while inserting (N·m·s/rad)
  double yaw_stiffness = 0.5;           // yaw stiffness while inserting (N·m/rad)
  double force_axis_damping = 150;      // along N z under force control (N·s/m)
  double anchor_trans = 1000;           // lateral stiffness while inserting, about where it entered (N/m)
};

// Where a path dipped deepest below the least-squares line of its height (z) over the horizontal
// distance travelled: (index, depth below the line in m); (-1, 0) if no point lies below it or
// the path has fewer than three points. The agent's seat for a slide that crossed the opening.
std::pair<int, double> DeepestDipBelowLine(const std::vector<Vector3>& path);

class InsertionAgent final : public Agent {
 public:
  explicit InsertionAgent(InsertionAgentParams params = {}) : p_(params) {}
  AgentOutput Step(const AgentInput& input) override;

  enum class Phase { kTare, kTilt, kDescend, kSlide, kLift, kRotate, kInsert, kRetreat, kDone };
  Phase phase() const { return phase_; }
  static const char* ToString(Phase phase);
  // The contact wrench on the peg at K, in N (gravity and bias removed), of the last step.
  const Vector6& contact_wrench_N() const { return contact_N_; }

 private:
  AgentOutput Command(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                      const Vector6& damping, const Vector6& V_ref = Vector6::Zero()) const;
  void Enter(Phase phase, double t, const Isometry3& X_NK);
  Vector6 ContactWrench(const Isometry3& X_NK, const Vector6& F_K_K) const;
  // Records p; true when it moved less than distance_m over the last window_s of this phase.
  bool Stalled(double t, const Vector3& p, double window_s, double distance_m);
  void Admit(double dt);
  void AfterSlide(double t, const Isometry3& X_NK, bool ran_away);

  InsertionAgentParams p_;
  Phase phase_ = Phase::kTare;
  bool started_ = false;
  double phase_start_s_ = 0;
  Isometry3 X_NK_start_ = Isometry3::Identity();   // K when the phase began
  Isometry3 X_NK_ref_ = Isometry3::Identity();     // the reference pose being moved
  // Gravity model from the tares: force in N, torque at rest in K, centre of mass × (in K).
  int tare_samples_ = 0;
  Vector3 f_rest_N_ = Vector3::Zero(), f_rest_K_ = Vector3::Zero();
  Vector3 tau_rest_K_ = Vector3::Zero(), tau_tilt_K_ = Vector3::Zero(), com_K_ = Vector3::Zero();
  Vector6 contact_N_ = Vector6::Zero();
  double best_depth_m_ = 0;
  double best_depth_time_s_ = 0;
  double stall_since_s_ = -1;
  double tilt_now_rad_ = 0;
  double yaw_hold_rad_ = 0;
  Matrix3 R_adm_ = Matrix3::Identity();   // admitted orientation (rotational admittance)
  Vector3 tau_filt_N_ = Vector3::Zero();
  int probe_ = -1;                        // probes done (-1: the first slide, 0: re-seated)
  bool last_lift_clean_ = false;          // the last lift re-seated in place
  double contact_z_m_ = 0;                // K's height at the first contact
  double best_drop_m_ = -1;               // deepest drop below it over the probes …
  Isometry3 X_N_best_ = Isometry3::Identity();  // … and where
  Isometry3 X_N_lift_ = Isometry3::Identity();  // where the current lift goes
  Isometry3 X_N_seat_ = Isometry3::Identity();  // K where the first slide stopped
  Vector3 anchor_N_ = Vector3::Zero();
  std::deque<std::pair<double, Vector3>> track_;  // (time, K) in the current phase
  std::vector<Vector3> slide_path_;               // K along the first slide
  bool blind_rotate_ = false;                     // straightening where nothing dropped in
};

}  // namespace kpam2
