// Keypoint agent for whiteboard wiping (paper Fig. 1a, Table I row 1), closed loop and its
// open-loop baseline.
//
// Input: the eraser's pad_center keypoint K (z out of the pad) in the nominal frame N (N = the
// perceived board_edge: on the writing surface at the strip's start, on the foot of the board's
// raised frame, x along the strip, y towards the frame, z up), and the wrist wrench re-expressed
// at K. "Pad down" is R_NK = Rx(π): K's x along N x, K's z along −N z. The strip to wipe is
// x ∈ [0, strip_length], y ∈ [−strip_width, 0] in N.
//
// Closed loop (force_feedback = true): tare the wrench at rest; move over the strip's start beside
// the frame, tare again with the pad tilted (how gravity's torque at K changes with the tilt); descend until the pad's normal contact force exceeds contact_force_N; then regulate
// the normal force to press_force_N (zero stiffness along N z, the measured normal force fed back
// through an integral term on the feed-forward), compliant in rotation about the pad's tangent
// axes so that the pad lies flat (a rotational admittance on the contact torque at K); push the
// pad towards the frame with lateral_force_N (zero stiffness along N y) until it stops against it,
// the admittance now also about the pad's normal so that its side lies along the frame; wipe along
// N x to the strip's end keeping both forces; lift off.
//
// Open loop (force_feedback = false): the same phases by the clock with the same gains, reading
// only the time and K's pose at its first step, never the wrench: the pad is commanded to
// open_press_depth_m below the perceived surface (by default press_force_N / stiff_trans, the
// depth that gives the closed loop's force if perception were exact), with its side on the
// perceived frame (y = −pad half-width).
#pragma once

#include <deque>
#include <string>

#include "agent/agent.h"

namespace kpam2 {

struct WipingAgentParams {
  bool force_feedback = true;          // closed loop; false: the open-loop baseline
  double strip_length_m = 0.25;        // wipe from x = 0 to this (m)
  double pad_half_width_m = 0.02;      // the pad's half-width across the strip, as perceived (m)
  double start_gap_m = 0.010;          // descend with the pad's side this far from the perceived frame (m)
  double tare_s = 0.15;                // wrench tare at rest (s)
  double move_time_s = 0.8;            // to above the strip's start (s) …
  double tilt_rad = 4.0 * M_PI / 180;  //     with the pad tilted by this (the closed loop's second tare) (rad)
  double hold_s = 0.1;                 // holds before the tilted tare and before descending (s)
  double level_time_s = 0.3;           // back to pad down (s)
  double approach_speed_mps = 0.02;    // descent far from the perceived surface (m/s)
  double contact_speed_mps = 0.005;    // within slow_zone of it (m/s)
  double slow_zone_m = 0.006;          // (m)
  double contact_force_N = 1.5;        // contact detection (N)
  double max_free_depth_m = 0.015;     // below the perceived surface without contact: give up (m)
  double press_force_N = 4.0;          // regulated normal force (N)
  double press_ramp_s = 0.25;          // ramp to it (s)
  double press_settle_s = 0.35;        // pressing before the lateral move (s)
  // Open loop: the pad is commanded this far below the perceived surface (m), the baseline's own
  // free parameter; 0: press_force_N / stiff_trans, the closed loop's force at exact perception.
  double open_press_depth_m = 0;
  double force_gain = 4.0;             // integral gain on the normal-force error (1/s)
  double force_correction_max_N = 3.0; // bound of the integral correction (N)
  double lateral_force_N = 2.5;        // towards the frame while registering and wiping (N)
  double register_max_s = 1.5;         // register at most this long (s)
  double register_stall_s = 0.15;      // stopped: moved less than register_stall_m over this (s)
  double register_stall_m = 0.0003;    // (m)
  double wipe_speed_mps = 0.05;        // along the strip (m/s) …
  double wipe_ramp_s = 0.5;            //     reached over this (s)
  double lift_m = 0.02;                // lift off at the end (m)
  double lift_time_s = 0.5;            // (s)
  double settle_s = 0.2;               // hold after lifting, then done (s)
  // Gains (rotational N·m/rad, N·m·s/rad; translational N/m, N·s/m), in N's axes. Free motion:
  // stiff; in contact: soft about the pad's tangent axes (N x, N y), yaw stiff.
  double stiff_rot = 50, stiff_trans = 3000;
  double damp_rot = 3, damp_trans = 120;
  double tangent_rot = 1.0, tangent_damp_rot = 0.3;
  double yaw_rot = 2.0;                // closed loop against the frame: about the pad's normal (N·m/rad)
  // Closed loop in contact: the reference orientation turns about the tangent axes with the
  // measured contact torque at K (a rotational admittance), until the pressure centre is at the
  // pad's centre — the pad lies flat.
  double adm_gain = 5.0;               // rad/(N·m·s)
  double adm_deadband_Nm = 0.002;      // (N·m)
  double adm_max_dev_rad = 8.0 * M_PI / 180;  // from pad-down in N (rad)
  // Anti-windup: the admitted orientation leads the pad's measured one by at most this (rad), so
  // that on a heavy wrist (slow to turn) the reference cannot run to the bound while the pad,
  // resting on one edge, still reads the same torque. 0: no bound.
  double adm_lead_max_rad = 0;
  double torque_filter_s = 0.02;       // low-pass of the contact torque (s)
  double force_axis_damping = 150;     // along a force-controlled axis (N·s/m)
};

class WipingAgent final : public Agent {
 public:
  explicit WipingAgent(WipingAgentParams params) : p_(params) {}
  AgentOutput Step(const AgentInput& input) override;

  enum class Phase { kTare, kMove, kDescend, kPress, kRegister, kWipe, kLift, kDone };
  static const char* ToString(Phase phase);
  Phase phase() const { return phase_; }
  // The contact force on the pad at K, in N (gravity and bias removed), of the last step.
  const Vector3& contact_force_N() const { return f_contact_N_; }

 private:
  AgentOutput Command(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                      const Vector6& damping, const Vector6& V_ref) const;
  void Enter(Phase phase, double t, const Isometry3& X_NK);
  AgentOutput StepClosed(const AgentInput& in);
  AgentOutput StepOpen(const AgentInput& in);
  // Turns R_adm_ with the contact torque about N x and N y, and about N z when `yaw` (the pad's
  // side against the frame: the frame's push aligns it); R_NK the pad's measured orientation.
  void Admit(const Vector3& tau_contact_N, const Matrix3& R_NK, double dt, bool yaw);

  WipingAgentParams p_;
  Phase phase_ = Phase::kTare;
  bool started_ = false;
  double t0_ = 0;
  double phase_start_s_ = 0;
  Isometry3 X_NK_start_ = Isometry3::Identity();  // K when the phase (open loop: the trial) began
  Isometry3 X_NK_ref_ = Isometry3::Identity();
  int tare_samples_ = 0;
  Vector3 f_rest_N_ = Vector3::Zero();
  Vector3 f_contact_N_ = Vector3::Zero();
  Vector3 tau_rest_K_ = Vector3::Zero();          // torque at K at rest (gravity, bias), in K
  Vector3 f_rest_K_ = Vector3::Zero();            // gravity's force at rest, in K
  Vector3 tau_tilt_K_ = Vector3::Zero();          // torque at K at rest, tilted
  Vector3 com_K_ = Vector3::Zero();               // the tool's centre of mass from K (across the tilt), in K
  Vector3 tau_filt_N_ = Vector3::Zero();          // filtered contact torque at K, in N
  Matrix3 R_adm_ = Matrix3::Identity();           // admitted orientation of K in N
  double correction_N_ = 0;                       // integral term on the normal force
  double wipe_x_m_ = 0;                           // the reference's progress along the strip
  std::deque<std::pair<double, double>> track_;   // (time, K's y) while registering
};

}  // namespace kpam2
