#include "agent/insertion_agent.h"

#include <algorithm>
#include <cmath>

namespace kpam2 {
namespace {

// "Upright" in N: K's z (out of the tip) along −N z, K's x along N x.
Matrix3 Upright() { return Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix(); }

// The lead direction in N's xy plane, and the tilt that makes the peg's rim lead there: tilting by
// θ about u = z × L leans the peg's axis towards L, which lowers the rim point on the L side.
const Vector3 kLead = Vector3(1, 1, 0).normalized();
const Vector3 kTiltAxis = Vector3::UnitZ().cross(kLead);
Matrix3 Tilted(double theta, double yaw = 0) {
  return Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
         Eigen::AngleAxisd(theta, kTiltAxis).toRotationMatrix() * Upright();
}

Vector6 Gains(double rot, double trans) {
  Vector6 g;
  g << rot, rot, rot, trans, trans, trans;
  return g;
}

}  // namespace

std::pair<int, double> DeepestDipBelowLine(const std::vector<Vector3>& path) {
  const int n = static_cast<int>(path.size());
  if (n < 3) return {-1, 0.0};
  std::vector<double> s(n, 0.0);
  for (int i = 1; i < n; ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).head<2>().norm();
  double ms = 0, mz = 0;
  for (int i = 0; i < n; ++i) ms += s[i] / n, mz += path[i].z() / n;
  double sss = 0, ssz = 0;
  for (int i = 0; i < n; ++i) sss += (s[i] - ms) * (s[i] - ms), ssz += (s[i] - ms) * (path[i].z() - mz);
  const double slope = sss > 0 ? ssz / sss : 0.0;
  std::pair<int, double> best{-1, 0.0};
  for (int i = 0; i < n; ++i) {
    const double below = mz + slope * (s[i] - ms) - path[i].z();
    if (below > best.second) best = {i, below};
  }
  return best;
}

const char* InsertionAgent::ToString(Phase phase) {
  switch (phase) {
    case Phase::kTare: return "tare";
    case Phase::kTilt: return "tilt";
    case Phase::kDescend: return "descend";
    case Phase::kSlide: return "slide";
    case Phase::kRotate: return "rotate";
    case Phase::kInsert: return "insert";
    case Phase::kRetreat: return "retreat";
    case Phase::kLift: return "lift";
    case Phase::kDone: return "done";
  }
  return "?";
}

void InsertionAgent::Enter(Phase phase, double t, const Isometry3& X_NK) {
  phase_ = phase;
  phase_start_s_ = t;
  X_NK_start_ = X_NK;
  best_depth_m_ = -X_NK.translation().z();
  best_depth_time_s_ = t;
  stall_since_s_ = -1;
  track_.clear();
}

AgentOutput InsertionAgent::Command(const Isometry3& X_NK_ref, const Vector6& F_ff, const Vector6& stiffness,
                                    const Vector6& damping, const Vector6& V_ref) const {
  AgentOutput out;
  out.command_N = ImpedanceCommand(X_NK_ref, F_ff, stiffness, damping, V_ref);
  out.phase = ToString(phase_);
  out.done = phase_ == Phase::kDone;
  return out;
}

Vector6 InsertionAgent::ContactWrench(const Isometry3& X_NK, const Vector6& F_K_K) const {
  // Gravity (and bias) at K for the present orientation: the force is constant in N; the torque is
  // c × f_K + b in K, with c × Δf identified from the upright and the tilted tare.
  const Matrix3& R = X_NK.linear();
  const Vector3 f_K = R.transpose() * f_rest_N_;
  const Vector3 tau_K = tau_rest_K_ + com_K_.cross(f_K - f_rest_K_);
  return Spatial(R * (Angular(F_K_K) - tau_K), R * Linear(F_K_K) - f_rest_N_);
}

void InsertionAgent::Admit(double dt) {
  // Rotational admittance: the reference orientation turns with the (filtered) contact torque
  // beyond a deadband, within max_dev of upright.
  tau_filt_N_ += std::min(1.0, dt / p_.torque_filter_s) * (Angular(contact_N_) - tau_filt_N_);
  Vector3 w;
  for (int i = 0; i < 3; ++i) {
    const double tau = tau_filt_N_[i];
    const double excess = std::copysign(std::max(0.0, std::abs(tau) - p_.adm_deadband_Nm), tau);
    w[i] = (i < 2 ? p_.adm_gain_tilt : p_.adm_gain_yaw) * excess;
  }
  if (w.norm() > 0) R_adm_ = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix() * R_adm_;
  const Eigen::AngleAxisd dev(R_adm_ * Upright().transpose());
  if (dev.angle() > p_.adm_max_dev_rad) {
    R_adm_ = Eigen::AngleAxisd(p_.adm_max_dev_rad, dev.axis()).toRotationMatrix() * Upright();
  }
}

void InsertionAgent::AfterSlide(double t, const Isometry3& X_NK, bool ran_away) {
  // The first slide found the seat (the lead rim point in the walls); re-seat there after a
  // lift, since a slide leaves stale contacts on the lip that hold the peg up. A seat where K
  // dropped entry_drop below the first contact has the tilted peg in: straighten it (after one
  // more clean re-seat if it slid there from elsewhere). Otherwise probe: round r shifts by
  // ±r·probe_step across L, then turns by ±r·probe_yaw_step about the hole axis, landing
  // probe_back behind the seat; when all fail, go back to the probe that went deepest.
  const int probes = 4 * static_cast<int>(p_.probe_rounds);
  const double drop = ran_away ? -1.0 : contact_z_m_ - X_NK.translation().z();
  if (probe_ >= 0 && drop > best_drop_m_) {
    best_drop_m_ = drop;
    X_N_best_ = X_NK;
  }
  X_NK_ref_ = X_NK;
  X_N_lift_ = X_NK;
  const bool clean = last_lift_clean_;
  last_lift_clean_ = false;
  if (probe_ < 0) {
    X_N_seat_ = ran_away ? X_NK_start_ : X_NK;
    if (ran_away && p_.dip_seat_m > 0) {
      const auto [i, below] = DeepestDipBelowLine(slide_path_);
      if (i >= 0 && below >= p_.dip_seat_m) X_N_seat_.translation() = slide_path_[i];
    }
    slide_path_.clear();
    X_N_lift_ = X_N_seat_;
    X_N_best_ = X_N_seat_;  // where "back to the deepest probe" goes if every probe runs away
    last_lift_clean_ = true;
  } else if (drop >= p_.entry_drop_m || probe_ >= probes) {
    if (drop < p_.entry_drop_m) X_N_lift_ = X_N_best_;
    if (clean && drop >= p_.entry_drop_m) {
      Enter(Phase::kRotate, t, X_NK);
      tilt_now_rad_ = p_.tilt_rad;
      R_adm_ = X_NK.linear();
      tau_filt_N_ = Angular(contact_N_);
      return;
    }
    if (probe_ >= probes + 1) {  // the deepest probe, re-seated: straighten there anyway
      Enter(Phase::kRotate, t, X_NK);
      blind_rotate_ = true;
      tilt_now_rad_ = p_.tilt_rad;
      R_adm_ = X_NK.linear();
      tau_filt_N_ = Angular(contact_N_);
      return;
    }
    if (drop < p_.entry_drop_m) probe_ = probes;
    last_lift_clean_ = true;
  } else {
    const int k = probe_, r = k / 4 + 1;
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    const bool turn = k % 4 >= 2;
    const double du = turn ? 0.0 : sign * r * p_.probe_step_m;
    const double dyaw = turn ? sign * r * p_.probe_yaw_step_rad : 0.0;
    X_N_lift_.linear() = Eigen::AngleAxisd(dyaw, Vector3::UnitZ()).toRotationMatrix() * X_N_seat_.linear();
    X_N_lift_.translation() = X_N_seat_.translation() + du * kTiltAxis - p_.probe_back_m * kLead;
  }
  ++probe_;
  Enter(Phase::kLift, t, X_NK);
}

bool InsertionAgent::Stalled(double t, const Vector3& p, double window_s, double distance_m) {
  track_.emplace_back(t, p);
  while (track_.front().first < t - window_s) track_.pop_front();
  return t - phase_start_s_ > window_s && (track_.back().second - track_.front().second).norm() < distance_m;
}

AgentOutput InsertionAgent::Step(const AgentInput& in) {
  const double t = in.time_s;
  const Isometry3& X_NK = in.keypoints_N.at(0).X_WK;
  const Vector3 p = X_NK.translation();
  const double depth = -p.z();
  if (!started_) {
    started_ = true;
    Enter(Phase::kTare, t, X_NK);
    X_NK_ref_ = X_NK;
  }
  const double elapsed = t - phase_start_s_;
  contact_N_ = ContactWrench(X_NK, in.F_K_K);
  const Vector3 f = Linear(contact_N_);
  const Vector6 stiff = Gains(p_.stiff_rot, p_.stiff_trans);
  const Vector6 damp = Gains(p_.damp_rot, p_.damp_trans);
  const Vector6 zero = Vector6::Zero();
  if (depth > best_depth_m_ + p_.stall_progress_m) {
    best_depth_m_ = depth;
    best_depth_time_s_ = t;
    stall_since_s_ = -1;
  }

  switch (phase_) {
    case Phase::kTare: {
      const double w = 1.0 / (++tare_samples_);
      f_rest_N_ += w * (X_NK.linear() * Linear(in.F_K_K) - f_rest_N_);
      tau_rest_K_ += w * (Angular(in.F_K_K) - tau_rest_K_);
      f_rest_K_ = X_NK.linear().transpose() * f_rest_N_;
      if (elapsed >= p_.tare_s) {
        tare_samples_ = 0;
        Enter(Phase::kTilt, t, X_NK);
      }
      return Command(X_NK_ref_, zero, stiff, damp);
    }
    case Phase::kTilt: {
      // Tilt and back off; then, at rest, a second tare identifies how gravity's torque at K
      // changes with the tilt.
      const double s = std::min(1.0, elapsed / p_.tilt_time_s);
      const Quaternion q0(X_NK_start_.linear()), q1(Tilted(p_.tilt_rad));
      X_NK_ref_.linear() = q0.slerp(s, q1).toRotationMatrix();
      const Vector3 target = -p_.back_off_m * kLead + Vector3(0, 0, X_NK_start_.translation().z());
      X_NK_ref_.translation() = (1 - s) * X_NK_start_.translation() + s * target;
      if (elapsed > p_.tilt_time_s + p_.settle_s) {
        const double w = 1.0 / (++tare_samples_);
        tau_tilt_K_ += w * (Angular(in.F_K_K) - tau_tilt_K_);
      }
      if (elapsed > p_.tilt_time_s + p_.settle_s + p_.tare_s) {
        const Vector3 d = X_NK.linear().transpose() * f_rest_N_ - f_rest_K_;
        if (d.squaredNorm() > 1e-6) com_K_ = d.cross(tau_tilt_K_ - tau_rest_K_) / d.squaredNorm();
        Enter(Phase::kDescend, t, X_NK);
      }
      return Command(X_NK_ref_, zero, stiff, damp);
    }
    case Phase::kDescend: {
      const double speed = p.z() > p_.slow_zone_m ? p_.approach_speed_mps : p_.contact_speed_mps;
      X_NK_ref_.translation().z() = std::min(X_NK_ref_.translation().z(), p.z() + 0.002) - speed * in.dt_s;
      if (f.z() > p_.contact_force_N || f.norm() > 1.5 * p_.contact_force_N) {
        if (probe_ < 0) contact_z_m_ = p.z();
        Enter(Phase::kSlide, t, X_NK);
      } else if (depth > p_.max_free_depth_m) {
        Enter(Phase::kInsert, t, X_NK);
      }
      return Command(X_NK_ref_, zero, stiff, damp, Spatial(Vector3::Zero(), Vector3(0, 0, -speed)));
    }
    case Phase::kSlide: {
      // Push the leading rim point towards the lead side with a lateral force and a regulated
      // down force, compliant in translation, so that it slides over the lip, drops into the
      // opening and slides along whatever wall it meets into the corner of the walls; it ends
      // where it stops moving.
      X_NK_ref_.translation() = p;
      Vector6 K = Gains(p_.stiff_rot, 0), D = Gains(p_.damp_rot, p_.slide_damping);
      K[2] = p_.slide_yaw_stiffness;
      D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), p_.lateral_push_N * kLead + Vector3(0, 0, -p_.press_force_N));
      if (probe_ < 0 && p_.dip_seat_m > 0) slide_path_.push_back(p);
      const bool stalled = Stalled(t, Vector3(p.x(), p.y(), 0), p_.stall_window_s, p_.stall_distance_m);
      const double travelled = (p - X_NK_start_.translation()).head<2>().norm();
      const bool ran_away = travelled > (probe_ < 0 ? p_.slide_max_m : p_.probe_slide_max_m);
      if (stalled || ran_away) AfterSlide(t, X_NK, ran_away);
      return Command(X_NK_ref_, F, K, D);
    }
    case Phase::kRotate: {
      // Straighten about the leading contact at a steady rate (lateral force compliant, pushed
      // into the walls), the orientation also yielding to the contact torque (admittance), so
      // the walls align the peg's yaw and tilt. Then insert.
      const double step = std::min(p_.rotate_rate_rad_s * in.dt_s, tilt_now_rad_);
      tilt_now_rad_ -= step;
      R_adm_ = Eigen::AngleAxisd(-step, kTiltAxis).toRotationMatrix() * R_adm_;
      Admit(in.dt_s);
      X_NK_ref_.linear() = R_adm_;
      X_NK_ref_.translation() = p;
      Vector6 K = Gains(p_.adm_stiffness, 0), D = Gains(p_.damp_rot, p_.slide_damping);
      D[5] = p_.force_axis_damping;
      double lateral = p_.rotate_lateral_N;
      if (blind_rotate_) {
        // Nothing dropped in, so no wall takes the lateral push: hold the place laterally instead
        // of pushing the peg away over the lip.
        lateral = 0;
        K[3] = K[4] = p_.anchor_trans;
        X_NK_ref_.translation().head<2>() = X_NK_start_.translation().head<2>();
      }
      const Vector6 F = Spatial(Vector3::Zero(), lateral * kLead + Vector3(0, 0, -p_.rotate_press_N));
      const bool entered = depth + X_NK_start_.translation().z() > p_.entry_depth_m;
      if (entered || (tilt_now_rad_ <= 0 && elapsed > p_.tilt_rad / p_.rotate_rate_rad_s + p_.settle_s)) {
        Enter(Phase::kInsert, t, X_NK);
        anchor_N_ = p;
      }
      return Command(X_NK_ref_, F, K, D);
    }
    case Phase::kInsert: {
      // Regulated down force, laterally anchored, the orientation yielding to the contact torque;
      // while the depth stalls, sweep the yaw and circle the tilt about the admitted orientation.
      if (stall_since_s_ < 0 && t - best_depth_time_s_ > p_.stall_time_s) stall_since_s_ = t;
      Admit(in.dt_s);
      Matrix3 R = R_adm_;
      Vector6 K = Gains(p_.adm_stiffness, p_.anchor_trans), D = Gains(p_.soft_damp_rot, p_.force_axis_damping);
      K[5] = 0;
      D[5] = p_.insert_damping;
      double push = p_.insert_force_N;
      if (stall_since_s_ >= 0) {
        const double ts = t - stall_since_s_;
        const double ph = 2 * M_PI * p_.wiggle_hz * ts;
        const double yaw = std::min(1.0, ts / p_.wiggle_ramp_s) * p_.wiggle_yaw_rad *
                           std::sin(2 * M_PI * p_.wiggle_yaw_hz * ts);
        R = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
            Eigen::AngleAxisd(p_.wiggle_rad * std::sin(ph), Vector3::UnitX()).toRotationMatrix() *
            Eigen::AngleAxisd(p_.wiggle_rad * std::cos(ph), Vector3::UnitY()).toRotationMatrix() * R;
        push = p_.wiggle_force_N;
      }
      X_NK_ref_.linear() = R;
      X_NK_ref_.translation() = Vector3(anchor_N_.x(), anchor_N_.y(), p.z());
      const double lateral = depth < p_.lateral_depth_m ? p_.insert_lateral_N : 0.0;
      const Vector6 F = Spatial(Vector3::Zero(), lateral * kLead + Vector3(0, 0, -push));
      const bool at_floor = stall_since_s_ >= 0 && t - stall_since_s_ > p_.floor_time_s && depth > p_.floor_min_depth_m;
      if (depth >= p_.target_depth_m || at_floor) {
        Enter(Phase::kDone, t, X_NK);
        X_NK_ref_ = X_NK;
      }
      return Command(X_NK_ref_, F, K, D);
    }
    case Phase::kLift: {
      // Lift off (clearing every contact), move to the next seat pose, then descend again.
      const double s = std::min(1.0, elapsed / p_.lift_time_s);
      const Vector3 up(0, 0, p_.lift_m);
      const Vector3 lifted = X_NK_start_.translation() + up, target = X_N_lift_.translation() + up;
      X_NK_ref_.translation() = s < 0.5 ? Vector3(X_NK_start_.translation() + 2 * s * up)
                                        : Vector3(lifted + (2 * s - 1) * (target - lifted));
      const Quaternion q0(X_NK_start_.linear()), q1(X_N_lift_.linear());
      X_NK_ref_.linear() = q0.slerp(std::max(0.0, 2 * s - 1), q1).toRotationMatrix();
      if (elapsed > p_.lift_time_s + p_.settle_s) Enter(Phase::kDescend, t, X_NK);
      return Command(X_NK_ref_, zero, stiff, damp);
    }
    case Phase::kRetreat: {
      X_NK_ref_ = X_NK;
      return Command(X_NK_ref_, zero, stiff, damp);
    }
    case Phase::kDone:
      return Command(X_NK_ref_, zero, Gains(p_.soft_rot, 500), damp);
  }
  return Command(X_NK_ref_, zero, stiff, damp);
}

}  // namespace kpam2
