#include "agent/open_loop_agent.h"

#include <algorithm>

namespace kpam2 {

AgentOutput OpenLoopAgent::Step(const AgentInput& in) {
  if (!started_) {
    started_ = true;
    t0_ = in.time_s;
    X_NK_start_ = in.keypoints_N.at(0).X_WK;
  }
  const double t = in.time_s - t0_;
  const Matrix3 upright = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  const double z0 = X_NK_start_.translation().z();
  const double descend_time = (z0 + p_.target_depth_m) / p_.descend_speed_mps;
  Isometry3 X_ref = Isometry3::Identity();
  Vector6 V = Vector6::Zero();
  AgentOutput out;
  if (t < p_.align_time_s) {
    const double s = t / p_.align_time_s;
    X_ref.linear() = Quaternion(X_NK_start_.linear()).slerp(s, Quaternion(upright)).toRotationMatrix();
    X_ref.translation() = (1 - s) * X_NK_start_.translation() + s * Vector3(0, 0, z0);
    out.phase = "align";
  } else {
    const double td = std::min(t - p_.align_time_s, descend_time);
    X_ref.linear() = upright;
    X_ref.translation() = Vector3(0, 0, z0 - p_.descend_speed_mps * td);
    if (td < descend_time) V = Spatial(Vector3::Zero(), Vector3(0, 0, -p_.descend_speed_mps));
    out.phase = td < descend_time ? "descend" : "hold";
    out.done = t > p_.align_time_s + descend_time + p_.settle_s;
  }
  out.command_N.type = KeypointCommand::Type::kImpedance;
  out.command_N.X_WK_ref = X_ref;
  out.command_N.V_WK_W = V;
  out.command_N.stiffness << p_.stiff_rot, p_.stiff_rot, p_.stiff_rot, p_.stiff_trans, p_.stiff_trans, p_.stiff_trans;
  out.command_N.damping << p_.damp_rot, p_.damp_rot, p_.damp_rot, p_.damp_trans, p_.damp_trans, p_.damp_trans;
  return out;
}

}  // namespace kpam2
