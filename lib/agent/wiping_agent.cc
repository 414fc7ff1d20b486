#include "agent/wiping_agent.h"

#include <algorithm>
#include <cmath>

namespace kpam2 {
namespace {

// "Pad down" in N: K's z (out of the pad) along −N z, K's x along N x.
Matrix3 PadDown() { return Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix(); }

// The move to the start, the same for both agents: to the start point with the pad turned by
// tilt_rad about N's (1, 1, 0) diagonal; a hold (the closed loop tares the wrist torque there, to
// learn how gravity's torque at K changes with the tilt); back to pad down.
const Vector3 kTiltAxis = Vector3(1, 1, 0).normalized();
double MoveDuration(const WipingAgentParams& p) { return p.move_time_s + 2 * p.hold_s + p.tare_s + p.level_time_s; }
// Whether the closed loop averages the tilted tare at `t` into the move.
bool InTiltedTare(const WipingAgentParams& p, double t) {
  return t > p.move_time_s + p.hold_s && t <= p.move_time_s + p.hold_s + p.tare_s;
}
Isometry3 MoveReference(const WipingAgentParams& p, const Isometry3& X_NK_start, const Vector3& target, double t) {
  const Matrix3 tilted = Eigen::AngleAxisd(p.tilt_rad, kTiltAxis).toRotationMatrix() * PadDown();
  const double s = std::min(1.0, t / p.move_time_s);
  const double level = std::clamp((t - p.move_time_s - p.hold_s - p.tare_s) / p.level_time_s, 0.0, 1.0);
  Isometry3 X = Isometry3::Identity();
  X.linear() = level > 0 ? Quaternion(tilted).slerp(level, Quaternion(PadDown())).toRotationMatrix()
                         : Quaternion(X_NK_start.linear()).slerp(s, Quaternion(tilted)).toRotationMatrix();
  X.translation() = (1 - s) * X_NK_start.translation() + s * target;
  return X;
}

Vector6 Gains(double rot, double trans) {
  Vector6 g;
  g << rot, rot, rot, trans, trans, trans;
  return g;
}

}  // namespace

const char* WipingAgent::ToString(Phase phase) {
  switch (phase) {
    case Phase::kTare: return "tare";
    case Phase::kMove: return "move";
    case Phase::kDescend: return "descend";
    case Phase::kPress: return "press";
    case Phase::kRegister: return "register";
    case Phase::kWipe: return "wipe";
    case Phase::kLift: return "lift";
    case Phase::kDone: return "done";
  }
  return "?";
}

void WipingAgent::Enter(Phase phase, double t, const Isometry3& X_NK) {
  phase_ = phase;
  phase_start_s_ = t;
  X_NK_start_ = X_NK;
  track_.clear();
}

AgentOutput WipingAgent::Command(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                                 const Vector6& damping, const Vector6& V_ref) const {
  AgentOutput out;
  out.command_N = ImpedanceCommand(X_NK_ref, F_ff, stiffness, damping, V_ref);
  out.phase = ToString(phase_);
  out.done = phase_ == Phase::kDone;
  return out;
}

void WipingAgent::Admit(const Vector3& tau_contact_N, const Matrix3& R_NK, double dt, bool yaw) {
  tau_filt_N_ += std::min(1.0, dt / p_.torque_filter_s) * (tau_contact_N - tau_filt_N_);
  Vector3 w = Vector3::Zero();
  for (int i = 0; i < (yaw ? 3 : 2); ++i) {
    const double tau = tau_filt_N_[i];
    w[i] = p_.adm_gain * std::copysign(std::max(0.0, std::abs(tau) - p_.adm_deadband_Nm), tau);
  }
  if (w.norm() > 0) R_adm_ = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix() * R_adm_;
  if (p_.adm_lead_max_rad > 0) {
    const Eigen::AngleAxisd lead(R_adm_ * R_NK.transpose());
    if (lead.angle() > p_.adm_lead_max_rad)
      R_adm_ = Eigen::AngleAxisd(p_.adm_lead_max_rad, lead.axis()).toRotationMatrix() * R_NK;
  }
  const Eigen::AngleAxisd dev(R_adm_ * PadDown().transpose());
  if (dev.angle() > p_.adm_max_dev_rad) {
    R_adm_ = Eigen::AngleAxisd(p_.adm_max_dev_rad, dev.axis()).toRotationMatrix() * PadDown();
  }
}

AgentOutput WipingAgent::Step(const AgentInput& in) { return p_.force_feedback ? StepClosed(in) : StepOpen(in); }

AgentOutput WipingAgent::StepClosed(const AgentInput& in) {
  const double t = in.time_s;
  const Isometry3& X_NK = in.keypoints_N.at(0).X_WK;
  const Vector3 p = X_NK.translation();
  if (!started_) {
    started_ = true;
    Enter(Phase::kTare, t, X_NK);
    X_NK_ref_ = X_NK;
  }
  const double elapsed = t - phase_start_s_;
  f_contact_N_ = X_NK.linear() * Linear(in.F_K_K) - f_rest_N_;
  // Gravity's torque at K for the present orientation: the rest torque plus c × Δf, with c (the
  // tool's centre of mass relative to K, across the gravity change) from the tilted tare.
  const Vector3 f_gravity_K = X_NK.linear().transpose() * f_rest_N_;
  const Vector3 tau_gravity_K = tau_rest_K_ + com_K_.cross(f_gravity_K - f_rest_K_);
  const Vector3 tau_contact_N = X_NK.linear() * (Angular(in.F_K_K) - tau_gravity_K);
  const Vector6 stiff = Gains(p_.stiff_rot, p_.stiff_trans), damp = Gains(p_.damp_rot, p_.damp_trans);
  const Vector6 zero = Vector6::Zero();
  // In contact: soft about the pad's tangent axes, stiff about its normal and in translation;
  // the force-controlled axes get zero stiffness below.
  Vector6 contact_stiff = stiff, contact_damp = damp;
  contact_stiff[0] = contact_stiff[1] = p_.tangent_rot;
  contact_damp[0] = contact_damp[1] = p_.tangent_damp_rot;
  const double y_start = -(p_.pad_half_width_m + p_.start_gap_m);
  // The normal force: feed-forward plus an integral of its error, once the ramp is done.
  const auto normal_push = [&](double ramp) {
    if (ramp >= 1.0) {
      correction_N_ += p_.force_gain * in.dt_s * (p_.press_force_N - f_contact_N_.z());
      correction_N_ = std::clamp(correction_N_, -p_.force_correction_max_N, p_.force_correction_max_N);
    }
    return -(ramp * p_.press_force_N + correction_N_);
  };

  switch (phase_) {
    case Phase::kTare: {
      const double w = 1.0 / (++tare_samples_);
      f_rest_N_ += w * (X_NK.linear() * Linear(in.F_K_K) - f_rest_N_);
      tau_rest_K_ += w * (Angular(in.F_K_K) - tau_rest_K_);
      f_rest_K_ = X_NK.linear().transpose() * f_rest_N_;
      if (elapsed >= p_.tare_s) {
        tare_samples_ = 0;
        Enter(Phase::kMove, t, X_NK);
      }
      return Command(X_NK_ref_, zero, stiff, damp, zero);
    }
    case Phase::kMove: {
      X_NK_ref_ = MoveReference(p_, X_NK_start_, Vector3(0, y_start, X_NK_start_.translation().z()), elapsed);
      if (InTiltedTare(p_, elapsed)) {
        const double w = 1.0 / (++tare_samples_);
        tau_tilt_K_ += w * (Angular(in.F_K_K) - tau_tilt_K_);
        const Vector3 d = X_NK.linear().transpose() * f_rest_N_ - f_rest_K_;
        if (d.squaredNorm() > 1e-6) com_K_ = d.cross(tau_tilt_K_ - tau_rest_K_) / d.squaredNorm();
      }
      if (elapsed > MoveDuration(p_)) Enter(Phase::kDescend, t, X_NK);
      return Command(X_NK_ref_, zero, stiff, damp, zero);
    }
    case Phase::kDescend: {
      const double speed = p.z() > p_.slow_zone_m ? p_.approach_speed_mps : p_.contact_speed_mps;
      X_NK_ref_.translation().z() = std::min(X_NK_ref_.translation().z(), p.z() + 0.002) - speed * in.dt_s;
      if (f_contact_N_.z() > p_.contact_force_N) {
        correction_N_ = 0;
        R_adm_ = PadDown();
        tau_filt_N_ = Vector3::Zero();
        Enter(Phase::kPress, t, X_NK);
      } else if (p.z() < -p_.max_free_depth_m) {
        Enter(Phase::kLift, t, X_NK);  // nothing where the surface was perceived
      }
      return Command(X_NK_ref_, zero, stiff, damp, Spatial(Vector3::Zero(), Vector3(0, 0, -speed)));
    }
    case Phase::kPress: {
      const double ramp = std::min(1.0, elapsed / p_.press_ramp_s);
      Admit(tau_contact_N, X_NK.linear(), in.dt_s, false);
      X_NK_ref_.linear() = R_adm_;
      X_NK_ref_.translation() = Vector3(X_NK_start_.translation().x(), X_NK_start_.translation().y(), p.z());
      Vector6 K = contact_stiff, D = contact_damp;
      K[5] = 0;
      D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), Vector3(0, 0, normal_push(ramp)));
      if (elapsed > p_.press_ramp_s + p_.press_settle_s) Enter(Phase::kRegister, t, X_NK);
      return Command(X_NK_ref_, F, K, D, zero);
    }
    case Phase::kRegister: {
      // Towards the frame under a light force until the pad stops against it.
      Admit(tau_contact_N, X_NK.linear(), in.dt_s, true);
      X_NK_ref_.linear() = R_adm_;
      X_NK_ref_.translation() = Vector3(X_NK_ref_.translation().x(), p.y(), p.z());
      Vector6 K = contact_stiff, D = contact_damp;
      K[2] = p_.yaw_rot;
      K[4] = K[5] = 0;
      D[4] = D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), Vector3(0, p_.lateral_force_N, normal_push(1.0)));
      track_.emplace_back(t, p.y());
      while (track_.front().first < t - p_.register_stall_s) track_.pop_front();
      const bool stalled =
          elapsed > p_.register_stall_s && std::abs(track_.back().second - track_.front().second) < p_.register_stall_m;
      if (stalled || elapsed > p_.register_max_s) {
        wipe_x_m_ = X_NK_ref_.translation().x();
        Enter(Phase::kWipe, t, X_NK);
      }
      return Command(X_NK_ref_, F, K, D, zero);
    }
    case Phase::kWipe: {
      const double speed = p_.wipe_speed_mps * std::min(1.0, elapsed / p_.wipe_ramp_s);
      wipe_x_m_ = std::min(p_.strip_length_m, wipe_x_m_ + speed * in.dt_s);
      const bool moving = wipe_x_m_ < p_.strip_length_m;
      Admit(tau_contact_N, X_NK.linear(), in.dt_s, true);
      X_NK_ref_.linear() = R_adm_;
      X_NK_ref_.translation() = Vector3(wipe_x_m_, p.y(), p.z());
      Vector6 K = contact_stiff, D = contact_damp;
      K[2] = p_.yaw_rot;
      K[4] = K[5] = 0;
      D[4] = D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), Vector3(0, p_.lateral_force_N, normal_push(1.0)));
      const Vector6 V = Spatial(Vector3::Zero(), Vector3(moving ? speed : 0.0, 0, 0));
      if (!moving && p.x() > p_.strip_length_m - 0.002) Enter(Phase::kLift, t, X_NK);
      return Command(X_NK_ref_, F, K, D, V);
    }
    case Phase::kLift: {
      const double s = std::min(1.0, elapsed / p_.lift_time_s);
      X_NK_ref_ = X_NK_start_;
      X_NK_ref_.translation().z() += s * p_.lift_m;
      if (elapsed > p_.lift_time_s + p_.settle_s) Enter(Phase::kDone, t, X_NK);
      return Command(X_NK_ref_, zero, stiff, damp, zero);
    }
    case Phase::kDone:
      return Command(X_NK_ref_, zero, stiff, damp, zero);
  }
  return Command(X_NK_ref_, zero, stiff, damp, zero);
}

AgentOutput WipingAgent::StepOpen(const AgentInput& in) {
  // The closed loop's path, timed by the clock: every phase lasts what it takes at the perceived
  // geometry with exact perception; the translation stays stiff, so the pad goes where perception
  // says the surface and the frame are.
  if (!started_) {
    started_ = true;
    t0_ = in.time_s;
    X_NK_start_ = in.keypoints_N.at(0).X_WK;
  }
  const double t = in.time_s - t0_;
  const Vector6 stiff = Gains(p_.stiff_rot, p_.stiff_trans), damp = Gains(p_.damp_rot, p_.damp_trans);
  Vector6 contact_stiff = stiff, contact_damp = damp;
  contact_stiff[0] = contact_stiff[1] = p_.tangent_rot;
  contact_damp[0] = contact_damp[1] = p_.tangent_damp_rot;
  const Vector6 zero = Vector6::Zero();
  const Vector3 p0 = X_NK_start_.translation();
  const double y_start = -(p_.pad_half_width_m + p_.start_gap_m), y_wipe = -p_.pad_half_width_m;
  // The baseline's own depth, or the one that gives the closed loop's force at exact perception.
  const double z_press = p_.open_press_depth_m > 0 ? -p_.open_press_depth_m : -p_.press_force_N / p_.stiff_trans;
  // Phase boundaries (s from the start).
  const double t_move = p_.tare_s, t_descend = t_move + MoveDuration(p_);
  const double fast = std::max(0.0, p0.z() - p_.slow_zone_m);
  const double t_slow = t_descend + fast / p_.approach_speed_mps;
  const double t_press = t_slow + (std::min(p0.z(), p_.slow_zone_m) - z_press) / p_.contact_speed_mps;
  const double t_register = t_press + p_.press_ramp_s + p_.press_settle_s;
  const double register_time = p_.start_gap_m / (p_.lateral_force_N / p_.force_axis_damping);
  const double t_wipe = t_register + register_time;
  const double t_lift = t_wipe + p_.strip_length_m / p_.wipe_speed_mps + 0.5 * p_.wipe_ramp_s;
  const double t_done = t_lift + p_.lift_time_s + p_.settle_s;

  Isometry3 X_ref = Isometry3::Identity();
  X_ref.linear() = PadDown();
  Vector6 V = zero, K = stiff, D = damp;
  if (t < t_move) {
    phase_ = Phase::kTare;
    X_ref = X_NK_start_;
  } else if (t < t_descend) {
    phase_ = Phase::kMove;
    X_ref = MoveReference(p_, X_NK_start_, Vector3(0, y_start, p0.z()), t - t_move);
  } else if (t < t_press) {
    phase_ = Phase::kDescend;
    const double z = t < t_slow ? p0.z() - p_.approach_speed_mps * (t - t_descend)
                                : std::min(p0.z(), p_.slow_zone_m) - p_.contact_speed_mps * (t - t_slow);
    X_ref.translation() = Vector3(0, y_start, z);
    V = Spatial(Vector3::Zero(), Vector3(0, 0, t < t_slow ? -p_.approach_speed_mps : -p_.contact_speed_mps));
  } else if (t < t_register) {
    phase_ = Phase::kPress;
    X_ref.translation() = Vector3(0, y_start, z_press);
    K = contact_stiff, D = contact_damp;
  } else if (t < t_wipe) {
    phase_ = Phase::kRegister;
    const double s = (t - t_register) / register_time;
    X_ref.translation() = Vector3(0, (1 - s) * y_start + s * y_wipe, z_press);
    K = contact_stiff, D = contact_damp;
  } else if (t < t_lift) {
    phase_ = Phase::kWipe;
    const double tw = t - t_wipe, T = p_.wipe_ramp_s, v = p_.wipe_speed_mps;  // the same speed ramp
    const double x = tw < T ? 0.5 * v * tw * tw / T : v * (tw - 0.5 * T);
    X_ref.translation() = Vector3(std::min(x, p_.strip_length_m), y_wipe, z_press);
    V = Spatial(Vector3::Zero(), Vector3(tw < T ? v * tw / T : v, 0, 0));
    K = contact_stiff, D = contact_damp;
  } else {
    phase_ = t < t_done ? Phase::kLift : Phase::kDone;
    const double s = std::min(1.0, (t - t_lift) / p_.lift_time_s);
    X_ref.translation() = Vector3(p_.strip_length_m, y_wipe, z_press + s * p_.lift_m);
  }
  return Command(X_ref, zero, K, D, V);
}

}  // namespace kpam2
