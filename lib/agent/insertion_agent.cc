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
Matrix3 Tilted(double theta) {
  return Eigen::AngleAxisd(theta, Vector3::UnitZ().cross(kLead)).toRotationMatrix() * Upright();
}

Vector6 Gains(double rot, double trans) {
  Vector6 g;
  g << rot, rot, rot, trans, trans, trans;
  return g;
}

}  // namespace

const char* InsertionAgent::ToString(Phase phase) {
  switch (phase) {
    case Phase::kTare: return "tare";
    case Phase::kTilt: return "tilt";
    case Phase::kDescend: return "descend";
    case Phase::kSlide: return "slide";
    case Phase::kRotate: return "rotate";
    case Phase::kInsert: return "insert";
    case Phase::kDone: return "done";
  }
  return "?";
}

void InsertionAgent::Enter(Phase phase, double t, const Isometry3& X_NK) {
  phase_ = phase;
  phase_start_s_ = t;
  X_NK_start_ = X_NK;
  best_depth_time_s_ = t;
  stall_since_s_ = -1;
}

AgentOutput InsertionAgent::Command(const Isometry3& X_NK_ref, const Vector6& V_ref, const Vector6& F_ff,
                                    const Vector6& stiffness, const Vector6& damping) const {
  AgentOutput out;
  out.command_N.type = KeypointCommand::Type::kImpedance;
  out.command_N.X_WK_ref = X_NK_ref;
  out.command_N.V_WK_W = V_ref;
  out.command_N.F_K_W = F_ff;
  out.command_N.stiffness = stiffness;
  out.command_N.damping = damping;
  out.command_N.R_W_gains = Matrix3::Identity();  // gains along N's axes
  out.phase = ToString(phase_);
  out.done = phase_ == Phase::kDone;
  return out;
}

AgentOutput InsertionAgent::Step(const AgentInput& in) {
  const double t = in.time_s;
  const Isometry3& X_NK = in.keypoints_N.at(0).X_WK;
  // Contact wrench on the peg, in N, with gravity and bias tared out (tared in N, where gravity
  // is constant while the peg tilts).
  const Vector6 F_N_raw = ReExpressWrench(X_NK.linear(), in.F_K_K);
  if (!started_) {
    started_ = true;
    Enter(Phase::kTare, t, X_NK);
    X_NK_ref_ = X_NK;
  }
  const double elapsed = t - phase_start_s_;
  const Vector6 F_N = F_N_raw - F_tare_N_;
  const Vector3 f = Linear(F_N);
  const Vector6 stiff = Gains(p_.stiff_rot, p_.stiff_trans);
  const Vector6 damp = Gains(p_.damp_rot, p_.damp_trans);
  const Vector6 zero = Vector6::Zero();

  switch (phase_) {
    case Phase::kTare: {
      F_tare_N_ = (F_tare_N_ * tare_samples_ + F_N_raw) / (tare_samples_ + 1);
      ++tare_samples_;
      if (elapsed >= p_.tare_s) Enter(Phase::kTilt, t, X_NK);
      return Command(X_NK_ref_, zero, zero, stiff, damp);
    }
    case Phase::kTilt: {
      const double s = std::min(1.0, elapsed / p_.tilt_time_s);
      const Quaternion q0(X_NK_start_.linear()), q1(Tilted(p_.tilt_rad));
      X_NK_ref_.linear() = q0.slerp(s, q1).toRotationMatrix();
      const Vector3 target(-p_.back_off_m * kLead.x(), -p_.back_off_m * kLead.y(), X_NK_start_.translation().z());
      X_NK_ref_.translation() = (1 - s) * X_NK_start_.translation() + s * target;
      if (elapsed >= p_.tilt_time_s + 0.1) Enter(Phase::kDescend, t, X_NK);
      return Command(X_NK_ref_, zero, zero, stiff, damp);
    }
    case Phase::kDescend: {
      const double speed = X_NK.translation().z() > p_.slow_zone_m ? p_.approach_speed_mps : p_.contact_speed_mps;
      X_NK_ref_.translation().z() = std::min(X_NK_ref_.translation().z(), X_NK.translation().z() + 0.002) -
                                    speed * in.dt_s;
      const Vector6 V = Spatial(Vector3::Zero(), Vector3(0, 0, -speed));
      if (f.z() > p_.contact_force_N || f.norm() > 1.5 * p_.contact_force_N) {
        Enter(Phase::kSlide, t, X_NK);
        slide_track_.clear();
      } else if (-X_NK.translation().z() > p_.target_depth_m * 0.5) {
        Enter(Phase::kInsert, t, X_NK);
        anchor_N_ = X_NK.translation();
      }
      return Command(X_NK_ref_, V, zero, stiff, damp);
    }
    case Phase::kSlide: {
      // Push the leading rim point towards the lead side with a lateral force and a regulated
      // down force, compliant in translation, so that it slides over the lip, drops into the
      // opening and slides along whatever wall it meets into the corner of the walls; it ends
      // where it stops moving.
      X_NK_ref_.translation() = X_NK.translation();
      slide_track_.emplace_back(t, X_NK.translation());
      while (slide_track_.front().first < t - p_.stall_window_s) slide_track_.erase(slide_track_.begin());
      const double moved = (slide_track_.back().second - slide_track_.front().second).head<2>().norm();
      const bool stalled = elapsed > p_.stall_window_s + 0.15 && moved < p_.stall_distance_m;
      Vector6 K = Gains(p_.stiff_rot, 0), D = Gains(p_.damp_rot, p_.slide_damping);
      K[2] = p_.yaw_stiffness;
      D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), p_.lateral_push_N * kLead + Vector3(0, 0, -p_.press_force_N));
      const double travelled = (X_NK.translation() - X_NK_start_.translation()).head<2>().norm();
      if (stalled || travelled > p_.slide_max_m) {
        Enter(Phase::kRotate, t, X_NK);
        tilt_now_rad_ = p_.tilt_rad;
      }
      return Command(X_NK_ref_, zero, F, K, D);
    }
    case Phase::kRotate: {
      tilt_now_rad_ = std::max(0.0, tilt_now_rad_ - p_.rotate_rate_rad_s * in.dt_s);
      X_NK_ref_.linear() = Tilted(tilt_now_rad_);
      X_NK_ref_.translation() = X_NK.translation();
      Vector6 K = Gains(p_.stiff_rot, 0), D = Gains(p_.damp_rot, p_.slide_damping);
      K[2] = p_.yaw_stiffness;
      D[5] = p_.force_axis_damping;
      const Vector6 F = Spatial(Vector3::Zero(), p_.lateral_push_N * kLead + Vector3(0, 0, -p_.press_force_N));
      if (tilt_now_rad_ <= 0 && elapsed > p_.tilt_rad / p_.rotate_rate_rad_s + 0.2) {
        Enter(Phase::kInsert, t, X_NK);
        best_depth_m_ = -X_NK.translation().z();
        anchor_N_ = X_NK.translation();
      }
      return Command(X_NK_ref_, zero, F, K, D);
    }
    case Phase::kInsert: {
      const double depth = -X_NK.translation().z();
      if (depth > best_depth_m_ + p_.stall_progress_m) {
        best_depth_m_ = depth;
        best_depth_time_s_ = t;
        stall_since_s_ = -1;
      } else if (t - best_depth_time_s_ > p_.stall_time_s && stall_since_s_ < 0) {
        stall_since_s_ = t;
      }
      // Upright and aligned with the perceived hole; while stalled, sweep yaw slowly and circle the
      // tilt a little, pushing more lightly, until the peg finds the way in.
      Matrix3 R = Upright();
      Vector6 K = Gains(p_.soft_rot, p_.anchor_trans), D = Gains(p_.damp_rot, p_.force_axis_damping);
      K[2] = p_.yaw_stiffness;
      K[5] = 0;
      double push = p_.insert_force_N;
      if (stall_since_s_ >= 0) {
        const double ts = t - stall_since_s_;
        const double ph = 2 * M_PI * p_.wiggle_hz * ts;
        R = Eigen::AngleAxisd(p_.wiggle_yaw_rad * std::sin(2 * M_PI * p_.wiggle_yaw_hz * ts), Vector3::UnitZ()).toRotationMatrix() *
            Eigen::AngleAxisd(p_.wiggle_rad * std::sin(ph), Vector3::UnitX()).toRotationMatrix() *
            Eigen::AngleAxisd(p_.wiggle_rad * std::cos(ph), Vector3::UnitY()).toRotationMatrix() * R;
        K[2] = p_.wiggle_yaw_stiffness;
        push = p_.wiggle_force_N;
      }
      X_NK_ref_.linear() = R;
      if (elapsed < p_.release_time_s) {
        // Off the walls with a light touch: nothing holds it laterally but damping.
        anchor_N_ = X_NK.translation();
        X_NK_ref_.translation() = X_NK.translation();
        K[3] = K[4] = 0;
        best_depth_time_s_ = t;
        const Vector6 F = Spatial(Vector3::Zero(), Vector3(0, 0, -p_.release_down_N) - p_.release_force_N * kLead);
        return Command(X_NK_ref_, zero, F, K, D);
      }
      X_NK_ref_.translation() = Vector3(anchor_N_.x(), anchor_N_.y(), X_NK.translation().z());
      const Vector6 F = Spatial(Vector3::Zero(), Vector3(0, 0, -push));
      const bool at_floor = stall_since_s_ >= 0 && t - stall_since_s_ > p_.floor_time_s && depth > 0.5 * p_.target_depth_m;
      if (depth >= p_.target_depth_m || at_floor) {
        Enter(Phase::kDone, t, X_NK);
        X_NK_ref_ = X_NK;
      }
      return Command(X_NK_ref_, zero, F, K, D);
    }
    case Phase::kDone:
      return Command(X_NK_ref_, zero, zero, Gains(p_.soft_rot, 500), damp);
  }
  return Command(X_NK_ref_, zero, zero, stiff, damp);
}

}  // namespace kpam2
