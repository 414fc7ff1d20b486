#include "agent/lego_agent.h"

#include <algorithm>
#include <cmath>

namespace kpam2 {
namespace {

Matrix3 Level() { return Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix(); }

Vector6 Gains(double rot, double trans) {
  Vector6 g;
  g << rot, rot, rot, trans, trans, trans;
  return g;
}

// Gains for force control along N z: lateral stiffness `lateral`, rotation `tilt` about x and y and
// `yaw` about z, no stiffness along z (the feed-forward force sets the push).
Vector6 ForceControlled(double tilt, double yaw, double lateral) {
  Vector6 g;
  g << tilt, tilt, yaw, lateral, lateral, 0;
  return g;
}

}  // namespace

const char* LegoAgent::ToString(Phase phase) {
  switch (phase) {
    case Phase::kTare: return "tare";
    case Phase::kLevel: return "level";
    case Phase::kDescend: return "descend";
    case Phase::kTest: return "test";
    case Phase::kSearch: return "search";
    case Phase::kPress: return "press";
    case Phase::kDone: return "done";
  }
  return "?";
}

void LegoAgent::Enter(Phase phase, double t, const Isometry3& X_NK) {
  phase_ = phase;
  phase_start_s_ = t;
  X_NK_start_ = X_NK;
  track_.clear();
}

bool LegoAgent::Stalled(double t, const Vector3& p) {
  track_.emplace_back(t, p);
  while (track_.front().first < t - p_.stall_window_s) track_.pop_front();
  return t - phase_start_s_ > p_.stall_window_s && (track_.back().second - track_.front().second).norm() < p_.stall_distance_m;
}

AgentOutput LegoAgent::Command(const Isometry3& X_ref, const Vector6& F_ff, const Vector6& stiffness,
                               const Vector6& damping, const Vector6& V_ref) const {
  AgentOutput out;
  out.command_N = ImpedanceCommand(X_ref, F_ff, stiffness, damping, V_ref);
  out.phase = ToString(phase_);
  out.done = phase_ == Phase::kDone;
  return out;
}

AgentOutput LegoAgent::Step(const AgentInput& in) {
  const double t = in.time_s;
  const Isometry3& X_NK = in.keypoints_N.at(0).X_WK;
  const Vector3 p = X_NK.translation();
  if (!started_) {
    started_ = true;
    Enter(Phase::kTare, t, X_NK);
    X_ref_ = X_NK;
  }
  const double elapsed = t - phase_start_s_;
  // The contact force on the brick, in N: the wrench at K minus what it read at rest in the air.
  const Vector3 f = X_NK.linear() * Linear(in.F_K_K) - f_rest_N_;
  const Vector6 stiff = Gains(p_.stiff_rot, p_.stiff_trans), damp = Gains(p_.damp_rot, p_.damp_trans);
  const Vector6 zero = Vector6::Zero();
  Vector6 force_damp = damp;
  force_damp[5] = p_.force_axis_damping;
  Vector6 soft_damp = force_damp;
  soft_damp.head<3>().setConstant(p_.soft_damp_rot);
  const auto push = [](double newtons) { return Spatial(Vector3::Zero(), Vector3(0, 0, -newtons)); };

  switch (phase_) {
    case Phase::kTare: {
      const double w = 1.0 / (++tare_samples_);
      f_rest_N_ += w * (X_NK.linear() * Linear(in.F_K_K) - f_rest_N_);
      if (elapsed >= p_.tare_s) Enter(Phase::kLevel, t, X_NK);
      return Command(X_ref_, zero, stiff, damp);
    }
    case Phase::kLevel: {
      // Level and centre the brick over the perceived target at the start height.
      const double s = std::min(1.0, elapsed / p_.level_time_s);
      X_ref_.linear() = Quaternion(X_NK_start_.linear()).slerp(s, Quaternion(Level())).toRotationMatrix();
      X_ref_.translation() = (1 - s) * X_NK_start_.translation() + s * Vector3(0, 0, X_NK_start_.translation().z());
      if (elapsed >= p_.level_time_s + 0.1) Enter(Phase::kDescend, t, X_NK);
      return Command(X_ref_, zero, stiff, damp);
    }
    case Phase::kDescend: {
      const double speed = p.z() > p_.stud_height_m + p_.slow_zone_m ? p_.approach_speed_mps : p_.contact_speed_mps;
      X_ref_.translation().z() = std::min(X_ref_.translation().z(), p.z() + 0.002) - speed * in.dt_s;
      if (f.z() > p_.contact_force_N || f.norm() > 1.5 * p_.contact_force_N) {
        contact_z_m_ = p.z();
        anchor_N_ = Vector3(p.x(), p.y(), 0);
        Enter(Phase::kTest, t, X_NK);
      } else if (p.z() < -p_.max_free_depth_m) {
        contact_z_m_ = p.z();
        anchor_N_ = Vector3(p.x(), p.y(), 0);
        Enter(Phase::kPress, t, X_NK);
      }
      return Command(X_ref_, zero, stiff, damp, Spatial(Vector3::Zero(), Vector3(0, 0, -speed)));
    }
    case Phase::kTest: {
      // A light push, compliant across and in yaw: inside the lead-in the studs pull it onto the grid.
      // Settling on the lead-ins (from the search): the yaw sweeps too, since a brick turned by
      // more than the clearance over its length stays on the slopes.
      const double sweep = settling_ ? std::min(1.0, elapsed / (0.5 * p_.settle_time_s)) * p_.settle_yaw_rad *
                                           std::sin(2 * M_PI * p_.settle_yaw_hz * elapsed)
                                     : 0.0;
      X_ref_.linear() = Eigen::AngleAxisd(sweep, Vector3::UnitZ()).toRotationMatrix() * Level();
      X_ref_.translation() = Vector3(anchor_N_.x(), anchor_N_.y(), p.z());
      if (contact_z_m_ - p.z() > p_.drop_m) {
        anchor_N_ = Vector3(p.x(), p.y(), 0);
        Enter(Phase::kPress, t, X_NK);
      } else if (!settling_ && elapsed > p_.test_time_s && contact_z_m_ > p_.stud_height_m - p_.low_contact_m) {
        spiral_angle_ = 0;  // touched about where the stud tops are perceived: search
        searched_s_ = 0;
        Enter(Phase::kSearch, t, X_NK);
      } else if (!settling_ && elapsed > p_.test_time_s) {
        // The nudge: a brick on the stud tops follows it; one already engaged (it may have gone
        // straight in on the way down) does not, and is pressed home.
        if (elapsed - in.dt_s <= p_.test_time_s) before_nudge_N_ = p;
        X_ref_.translation().x() += p_.nudge_m;
        if (elapsed > p_.test_time_s + p_.nudge_time_s) {
          if ((p - before_nudge_N_).head<2>().norm() < p_.nudge_moved_m) {
            Enter(Phase::kPress, t, X_NK);
          } else {
            spiral_angle_ = 0;
            searched_s_ = 0;
            Enter(Phase::kSearch, t, X_NK);
          }
        }
        return Command(X_ref_, push(p_.test_force_N), ForceControlled(p_.soft_tilt, p_.soft_yaw, p_.stiff_trans),
                       soft_damp);
      } else if (settling_ && elapsed > p_.settle_time_s) {
        anchor_N_ = spiral_anchor_N_;  // back onto the spiral where it left it
        settling_ = false;
        searched_s_ = 0;
        Enter(Phase::kSearch, t, X_NK);
      }
      return Command(X_ref_, push(p_.test_force_N),
                     ForceControlled(p_.soft_tilt, settling_ ? p_.settle_yaw_stiffness : p_.soft_yaw, p_.soft_trans),
                     soft_damp);
    }
    case Phase::kSearch: {
      // An Archimedean spiral r = pitch · angle / 2π about where it first touched, at a constant
      // speed along the path, under a light push; it ends where K drops.
      const double r = p_.search_pitch_m * spiral_angle_ / (2 * M_PI);
      spiral_angle_ += p_.search_speed_mps * in.dt_s / std::max(r, 0.5 * p_.search_pitch_m);
      const double r_next = p_.search_pitch_m * spiral_angle_ / (2 * M_PI);
      X_ref_.linear() = Level();
      X_ref_.translation() =
          Vector3(anchor_N_.x() + r_next * std::cos(spiral_angle_), anchor_N_.y() + r_next * std::sin(spiral_angle_), p.z());
      searched_s_ += in.dt_s;
      if (contact_z_m_ - p.z() > p_.drop_m) {
        anchor_N_ = Vector3(p.x(), p.y(), 0);
        Enter(Phase::kPress, t, X_NK);
      } else if (contact_z_m_ - p.z() > p_.dip_m && searched_s_ > p_.settle_every_s) {
        // Partly on the lead-ins: stop pulling it along and let the slopes centre it.
        spiral_anchor_N_ = anchor_N_;
        anchor_N_ = Vector3(p.x(), p.y(), 0);
        settling_ = true;
        Enter(Phase::kTest, t, X_NK);
      } else if (r_next > p_.search_radius_m) {
        Enter(Phase::kDone, t, X_NK);  // nowhere within half a pitch: it stays where it is
      }
      return Command(X_ref_, push(p_.search_force_N),
                     ForceControlled(p_.soft_tilt, p_.search_yaw, p_.search_stiffness), soft_damp);
    }
    case Phase::kPress: {
      // Home: a regulated push, soft across and in rotation so that the studs square the brick up.
      // The yaw sweeps as while settling: a brick caught on the lead-ins by its turn goes down when
      // the sweep squares it; a seated one does not move. Done when it has stopped going down.
      const double ramp = std::clamp((elapsed - p_.press_sweep_after_s) / (0.5 * p_.settle_time_s), 0.0, 1.0);
      const double sweep = ramp * p_.settle_yaw_rad * std::sin(2 * M_PI * p_.settle_yaw_hz * elapsed);
      X_ref_.linear() = Eigen::AngleAxisd(sweep, Vector3::UnitZ()).toRotationMatrix() * Level();
      X_ref_.translation() = Vector3(anchor_N_.x(), anchor_N_.y(), p.z());
      const bool stalled = Stalled(t, p);
      if ((stalled && elapsed > p_.press_sweep_after_s + p_.settle_time_s) || elapsed > p_.press_max_s)
        Enter(Phase::kDone, t, X_NK);
      Vector6 d = force_damp;
      d.head<3>().setConstant(p_.press_damp_rot);
      return Command(X_ref_, push(p_.press_force_N),
                     ForceControlled(p_.press_tilt_stiffness, ramp > 0 ? p_.settle_yaw_stiffness : p_.press_yaw_stiffness,
                                     p_.press_lateral_stiffness),
                     d);
    }
    case Phase::kDone: {
      // Keep the brick where it is with a light push.
      Vector6 d = force_damp;
      d.head<3>().setConstant(p_.press_damp_rot);
      X_ref_.translation() = Vector3(X_NK_start_.translation().x(), X_NK_start_.translation().y(), p.z());
      return Command(X_ref_, push(p_.search_force_N),
                     ForceControlled(p_.press_tilt_stiffness, p_.press_yaw_stiffness, p_.press_lateral_stiffness), d);
    }
  }
  return Command(X_ref_, zero, stiff, damp);
}

}  // namespace kpam2
