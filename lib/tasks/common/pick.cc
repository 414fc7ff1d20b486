#include "tasks/common/pick.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/error.h"
#include "control/gripper.h"
#include "tasks/task.h"
#include "tasks/common/pick_detection.h"
#include "tasks/common/pick_scene.h"
#include "tasks/common/task_common.h"
#include "objects/peg_hole.h"
#include "planning/kpam_target.h"
#include "render/renderer.h"
#include "robot/ik_branches.h"
#include "sim/robot_io.h"
#include "viz/depth_views.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

constexpr double kSettleLying_s = 1.0;      // a lying object may roll onto a face first
constexpr double kPreGraspHeightM = 0.06;   // above the grasp, fingers open
constexpr double kLiftM = 0.005;           // lifted on friction alone, then held rigidly (tight grasp)
constexpr double kAboveTargetM = 0.08;      // transfer to above the target, then descend
constexpr double kStandUpClearanceM = 0.0015;  // a lying object stood up (Regrasp) is let go this far above the table,
constexpr int kStandUpTurns = 8;               // turned about its axis by one of these many turns,
constexpr double kLeaveBackM = 0.10, kLeaveUpM = 0.10;  // and the hand backs away so far, and up, before it goes home
constexpr double kMinFingerQ = 0.0003;      // closed further than this: nothing between the fingers
constexpr int kPickSolverIterations = 200;  // see RunScenarioPick
constexpr int kMaxTurnsTried = 8;           // symmetric turns of the keypoint the target tries

VectorX WithFingers(VectorX q, const std::vector<int>& fingers, double opening) {
  for (int i : fingers) q[i] = opening;
  return q;
}

// Plays a joint-space straight line from q0 to q1 (smoothstep timing) in position mode, then holds;
// with grip_force_N > 0 the fingers squeeze the held object with it instead (sim::HoldWithFingers).
void MoveJoints(sim::World& w, const VectorX& q0, const VectorX& q1, double duration_s, double hold_s,
                double grip_force_N = 0, const std::vector<int>& fingers = {}) {
  const double dt = w.params().time_step_s;
  for (double t = 0; t < duration_s + hold_s; t += dt) {
    const double s = std::min(1.0, t / duration_s), e = s * s * (3 - 2 * s);
    w.SetJointCommand(q0 + e * (q1 - q0));
    if (grip_force_N > 0) sim::HoldWithFingers(w, fingers, grip_force_N);
    w.Step();
  }
}

// The gripper's command (control/gripper.h) on top of `command`, from the world's finger state.
VectorX FingerForces(const sim::World& w, VectorX command, const std::vector<int>& fingers, double force_N) {
  SetFingerForces(w.q(), w.v(), fingers, force_N, &command);
  return command;
}

// Closes the fingers as a gripper with force control does (FingerForces), the arm held at q_arm;
// the contact decides where they stop.
void CloseFingers(sim::World& w, const VectorX& q_arm, const std::vector<int>& fingers, double force_N, double duration_s) {
  std::vector<JointMode> modes(q_arm.size(), JointMode::kPosition);
  for (int i : fingers) modes[i] = JointMode::kTorque;
  w.SetJointModes(modes);
  const double dt = w.params().time_step_s;
  VectorX command = q_arm;
  for (double t = 0; t < duration_s; t += dt) {
    w.SetJointCommand(FingerForces(w, command, fingers, force_N));
    w.Step();

  }
}

// The lowest z of the object's collision geometry at X_WO (boxes by their corners; round shapes by
// their bounding spheres; meshes, which pegs do not use for collision, are not counted).
double LowestPoint(const objects::ObjectInstance& o, const Isometry3& X_WO) {
  double lo = 1e9;
  for (const Geometry& g : o.collision) {
    const Isometry3 X_WG = X_WO * g.X_LG;
    if (g.shape == Geometry::Shape::kBox) {
      for (int k = 0; k < 8; ++k) {
        const Vector3 c(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5);
        lo = std::min(lo, (X_WG * c.cwiseProduct(g.size)).z());
      }
    } else if (g.shape != Geometry::Shape::kMesh) {
      lo = std::min(lo, X_WG.translation().z() - std::hypot(g.radius, 0.5 * g.length));
    }
  }
  return lo == 1e9 ? 0.0 : lo;
}

// The planning scene before anything is seen: the table and the fixture where it is perceived.
std::unique_ptr<sim::World> NewScene(const RobotModel& robot, const PickSetup& s) {
  auto scene = std::make_unique<sim::World>(robot, Isometry3::Identity(), s.sim);
  scene->AddBody(TableBody());
  scene->AddBody(FromInstance(*s.fixture, s.X_WH_est));
  return scene;
}

// The pick as named steps on one world (RunPickAndPlace): each step either moves the pick on or
// ends it with out_.failure and out_.detail set (it returns false).
class Pick {
 public:
  Pick(const RobotModel& robot, const PickSetup& s)
      : robot_(robot),
        s_(s),
        w_(robot, Isometry3::Identity(), s.sim),
        scene_(NewScene(robot, s)),
        tool_(robot.LinkIndex(ArmFrames{}.tool_link)),
        fingers_(FingerJoints(robot)),
        n_(robot.num_positions()),
        rng_(s.seed) {
    w_.AddBody(TableBody());
    w_.AddBody(FromInstance(*s.fixture, s.X_WH));
    object_ = w_.AddBody(FromInstance(*s.object, s.X_WO_table));
  }

  PickOutcome Run() {
    if (!GoHome()) return out_;
    const double t0 = w_.time_s();
    try {
      for (double t = 0; t < s_.settle_s; t += s_.sim.time_step_s) w_.Step();  // the object settles
      // (Found lying and to be stood up first: stood up, then picked standing, Regrasp.)
      const auto stand_up = [&] { return Grasp() && Lift() && Regrasp() && LookAndDetect(); };
      out_.ok = LookAndDetect() && (!(Lying() && s_.regrasp_lying && s_.held_by_fingers) || stand_up()) && Grasp() &&
                Lift() && PlanTransfer() && Transfer();
    } catch (const sim::SimulationDiverged& e) {
      out_.failure = Failure::kSimDiverged;
      out_.detail = e.what();
    }
    out_.sim_time_s = w_.time_s() - t0;  // (also of a pick that failed)
    return out_;
  }

 private:
  // From the seed; `other_branches` (a checked path's only, PlanPathTo): else the wrist's other branches.
  IkResult Ik(const Isometry3& X_WG, const VectorX& seed, const RobotModel& m, bool other_branches = false) const {
    const auto solve = other_branches ? SolveInverseKinematicsOverBranches : SolveInverseKinematics;
    return solve(m, Isometry3::Identity(), tool_, Isometry3::Identity(), X_WG, seed, 1500);
  }
  // Whether the object touches both fingers (the last step's contacts; `pressing`: only points
  // that bore a load, as a held object's contacts persist from step to step).
  bool BothFingersTouch(bool pressing = false) const {
    bool left = false, right = false;
    for (const sim::Contact& c : w_.Contacts()) {
      const bool obj = c.body_a == s_.object->name || c.body_b == s_.object->name;
      if (!obj || (pressing && c.normal_force_N <= 0)) continue;
      left |= c.body_a == "gripper_left_finger" || c.body_b == "gripper_left_finger";
      right |= c.body_a == "gripper_right_finger" || c.body_b == "gripper_right_finger";
    }
    return left && right;
  }

  Isometry3 FkTool(const VectorX& q) const { return CalcLinkPoses(w_.robot(), Isometry3::Identity(), q)[tool_]; }
  bool Fail(Failure f, const std::string& detail) {
    out_.failure = f;
    out_.detail = detail;
    return false;
  }

  // Whether the detection finds the object lying: its keypoint's axis within 45° of horizontal.
  bool Lying() const { return std::abs(det_.X_WK.linear().col(2).z()) < std::cos(M_PI / 4); }

  // Home: the gripper above the pick region, pointing down, position-controlled there.
  bool GoHome() {
    VectorX seed = VectorX::Zero(n_);
    seed[1] = 0.5;
    seed[3] = -1.6;
    seed[5] = 1.0;
    seed[0] = std::atan2(s_.look_at_W.y(), s_.look_at_W.x());
    Isometry3 X_WG_home = Isometry3::Identity();
    X_WG_home.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    X_WG_home.translation() = s_.look_at_W + Vector3(0, 0, 0.30);
    const IkResult home = Ik(X_WG_home, seed, robot_);
    if (!home.converged) return Fail(Failure::kIkFailed, "no home configuration above the pick region");
    q_home_ = home.q;
    w_.SetRobotState(q_home_, VectorX::Zero(n_));
    w_.SetJointModes(std::vector<JointMode>(n_, JointMode::kPosition));
    w_.SetJointCommand(q_home_);
    return true;
  }

  // Look: the camera on the gripper at each view around the region's centre. The arm is put at
  // each (collision-free) view configuration for the picture and back home; nothing touches. Then
  // the detector finds the keypoint in the cloud.
  bool LookAndDetect() {
    int views_taken = 0;
    const auto intrinsics =
        render::CameraIntrinsics::FromVerticalFov(s_.camera.width, s_.camera.height, s_.camera.fov_y_rad);
    for (const CameraView& v : s_.views) {
      const Vector3 dir(std::cos(v.elevation_rad) * std::cos(v.azimuth_rad),
                        std::cos(v.elevation_rad) * std::sin(v.azimuth_rad), std::sin(v.elevation_rad));
      const Isometry3 X_WC_want = render::LookAt(s_.look_at_W + s_.view_distance_m * dir, s_.look_at_W, Vector3::UnitZ());
      const IkResult r = Ik(X_WC_want * s_.camera.X_GC.inverse(), q_home_, robot_);
      if (!r.converged || !scene_->RobotCollisions(r.q, 0.0).empty()) continue;
      w_.SetRobotState(r.q, VectorX::Zero(n_));
      const std::vector<DepthView> view = viz::RenderDepthViews(w_, {FkTool(r.q) * s_.camera.X_GC}, intrinsics);
      const std::vector<Vector3> seen = SegmentCloud(view, viz::BodySegmentId(object_), s_.camera.noise, rng_);
      cloud_.insert(cloud_.end(), seen.begin(), seen.end());
      ++views_taken;
    }
    w_.SetRobotState(q_home_, VectorX::Zero(n_));
    out_.cloud_points = static_cast<int>(cloud_.size());
    if (!cloud_.empty()) scene_object_ = scene_->AddBody(CloudBody(cloud_));
    DetectionInput din;
    din.cloud_W = cloud_;
    din.X_WK_true = w_.BodyPose(object_) * s_.object->keypoints.at(s_.held_keypoint);
    out_.X_WK_true = din.X_WK_true;
    det_ = s_.detector->Detect(din, rng_);
    if (!det_.ok) {
      return Fail(Failure::kGraspFailed, "no keypoint detection: " + det_.detail + " (" + std::to_string(views_taken) +
                                             " of " + std::to_string(s_.views.size()) + " views reachable)");
    }
    out_.X_WK_detected = det_.X_WK;
    // The space it may fill, for when it is held (on the table the seen surface is what the
    // approach must clear: the volume, down to the table, would hold the fingers' way in).
    if (!cloud_.empty()) scene_volume_ = scene_->AddBody(CloudVolumeBody(cloud_, det_.X_WK, &X_W_volume_));
    // The detection's angle error up to the fit's symmetry (a square's quarter turns are one).
    out_.detection_error_rad = M_PI;
    const int n_sym = std::max(1, s_.symmetry_order);
    for (int k = 0; k < n_sym; ++k) {
      const Matrix3 R_sym = din.X_WK_true.linear() * Eigen::AngleAxisd(2 * M_PI * k / n_sym, Vector3::UnitZ());
      out_.detection_error_rad =
          std::min(out_.detection_error_rad, Eigen::AngleAxisd(R_sym.transpose() * det_.X_WK.linear()).angle());
    }
    return true;
  }

  // Grasp: planned on the cloud, the approach checked for collisions with the fingers open, then
  // executed: position-controlled to 1 mm outside the planned width, force-controlled shut. An
  // object the detection finds lying (its keypoint's axis within 45° of horizontal) is held at its
  // end away from the keypoint (a peg's handle), one standing at its top.
  bool Grasp() {
    const Vector3 z_K = det_.X_WK.linear().col(2);
    const bool lying = Lying();
    if (lying) {  // its length along its axis, from the cloud
      double lo = 1e9, hi = -1e9;
      for (const Vector3& p : cloud_) lo = std::min(lo, -p.dot(z_K)), hi = std::max(hi, -p.dot(z_K));
      extent_ = cloud_.empty() ? 0 : hi - lo;
    }
    planning::GraspPlan plan = lying ? planning::PlanTopGraspAtEnd(cloud_, 0.0, -z_K, s_.gripper)
                                     : planning::PlanTopGrasp(cloud_, 0.0, s_.gripper);
    VectorX q_pre, q_grasp;
    double opening = 0;
    std::string why = plan.detail;
    for (int attempt = 0; attempt < 2 && plan.ok; ++attempt) {
      opening = std::min(0.5 * plan.opening_m, 0.5 * s_.gripper.max_opening_m);
      Isometry3 X_pre = plan.X_WG;
      X_pre.translation().z() += kPreGraspHeightM;
      const IkResult a = Ik(X_pre, q_home_, robot_);
      const IkResult b = Ik(plan.X_WG, a.q, robot_);
      if (a.converged && b.converged) {
        q_pre = WithFingers(a.q, fingers_, opening);
        q_grasp = WithFingers(b.q, fingers_, opening);
        const std::string hit = SegmentCollision(*scene_, q_pre, q_grasp, {"perceived_object_volume"});
        if (hit.empty()) break;
        why = "the approach collides: " + hit;
      } else {
        why = "no arm configuration for the grasp";
      }
      q_grasp.resize(0);
      if (lying) break;  // (across the end would close along the axis)
      if (attempt == 0) plan = planning::PlanTopGraspAcross(cloud_, 0.0, plan.X_WG.linear().col(1), s_.gripper);
    }
    if (q_grasp.size() == 0) return Fail(Failure::kGraspFailed, why.empty() ? plan.detail : why);
    grasp_opening_ = opening;
    MoveJoints(w_, q_home_, q_pre, 1.0, 0.1);
    MoveJoints(w_, q_pre, q_grasp, 0.8, 0.2);
    MoveJoints(w_, q_grasp, WithFingers(q_grasp, fingers_, 0.5 * plan.width_m + 0.001), 0.5, 0.1);
    CloseFingers(w_, q_grasp, fingers_, s_.grip_force_N, 0.4);
    // Held? Both fingers stopped short of closing, on the object.
    q_closed_ = w_.q();
    out_.finger_q = 0;
    for (int i : fingers_) out_.finger_q += 0.5 * q_closed_[i];
    if (out_.finger_q < kMinFingerQ || !BothFingersTouch()) {
      return Fail(Failure::kGraspFailed,
                  out_.finger_q < kMinFingerQ ? "the fingers closed on nothing" : "only one finger touches the object");
    }
    // X_GK from the detection and the gripper pose from kinematics (Sec. III-A): detection error
    // and whatever the closing fingers did to the object both end up in it.
    X_WG_grasp_ = FkTool(q_closed_);
    out_.X_GK_est = X_WG_grasp_.inverse() * det_.X_WK;
    return true;
  }

  // Lift on friction alone; the object came up if its material point at G (between the pads)
  // rose with the gripper (a lying peg held at its handle may pivot about its tip, which stays on
  // the table). Then the tight grasp holds it where it came up.
  bool Lift() {
    const VectorX q_hold = q_closed_;
    Isometry3 X_lift = X_WG_grasp_;
    X_lift.translation().z() += kLiftM;
    const IkResult lift = Ik(X_lift, q_closed_, robot_);
    if (!lift.converged) return Fail(Failure::kIkFailed, "no configuration to lift");
    const Vector3 p_O_grip = w_.BodyPose(object_).inverse() * X_WG_grasp_.translation();
    const double z_before = X_WG_grasp_.translation().z();
    const VectorX q_lift = lift.q;
    const double dt = s_.sim.time_step_s;
    for (double t = 0; t < 0.4; t += dt) {  // the short lift on friction, fingers still squeezing
      const double e = std::min(1.0, t / 0.3);
      w_.SetJointCommand(FingerForces(w_, q_hold + (e * e * (3 - 2 * e)) * (q_lift - q_hold), fingers_, s_.grip_force_N));
      w_.Step();
    }
    X_WG_lifted_ = FkTool(w_.q());
    if ((w_.BodyPose(object_) * p_O_grip).z() - z_before < 0.7 * kLiftM) {
      return Fail(Failure::kObjectDropped, "the object did not come up with the gripper");
    }
    out_.X_GO = X_WG_lifted_.inverse() * w_.BodyPose(object_);
    if (s_.held_by_fingers)
      w_.SetHeldBody(object_);  // the fingers go on squeezing it (Transfer)
    else
      w_.AttachBody(object_, ArmFrames{}.tool_link, out_.X_GO);
    // The planning scene's object goes with the hand as the grasp left it (by kinematics: the
    // cloud's frame is W, the volume's the detection's).
    if (scene_object_ >= 0) scene_->AttachBody(scene_object_, ArmFrames{}.tool_link, X_WG_grasp_.inverse());
    if (scene_volume_ >= 0) scene_->AttachBody(scene_volume_, ArmFrames{}.tool_link, X_WG_grasp_.inverse() * X_W_volume_);
    if (!s_.held_by_fingers) w_.SetJointModes(std::vector<JointMode>(n_, JointMode::kPosition));  // fingers hold where they closed
    return true;
  }

  // The kPAM target: the perceived keypoint onto the perceived closed-loop start (above the
  // fixture), its z and x along the start's (PlanPathTo). For a task with an n-fold symmetric fit the keypoint
  // may as well be taken turned by k·360°/n about its z (the same object, relabelled); the turns
  // are ordered by how near their x is to the start's (the first wins a tie below). Each turn's
  // target, arm configurations and collision-checked path (up, across, down); of those that work,
  // the one whose start configuration keeps the arm's joints farthest from their limits (the
  // closed loop moves from there), reported (PickOutcome::keypoint_turn_rad) so that the trial
  // starts where the pick ended.
  bool PlanTransfer() {
    if (!PlanPathTo(s_.X_WK_start_est, false)) return false;
    out_.keypoint_turn_rad = best_->turn;
    out_.X_GK_est = out_.X_GK_est * Isometry3(Eigen::AngleAxisd(best_->turn, Vector3::UnitZ()));
    return true;
  }

  // The path (best_) that brings the perceived keypoint from the lift to X_WK_goal (its point, z
  // and x), as PlanTransfer says; `touches_table`: the goal is on the table (Regrasp), so the last
  // segment's check leaves the table out.
  bool PlanPathTo(const Isometry3& X_WK_goal, bool touches_table) {
    static const std::vector<std::string> kNone, kTable{"table"};
    best_.reset();
    const Isometry3 X_WK_now = X_WG_lifted_ * out_.X_GK_est;
    planning::KpamTargetProblem prob;
    planning::KeypointPointTerm pt;
    pt.target_W = X_WK_goal.translation();
    prob.points = {pt};
    planning::KeypointAxisTerm az;
    az.axis_K = Vector3::UnitZ();
    az.target_W = X_WK_goal.linear().col(2);
    const Vector3 x_start = X_WK_goal.linear().col(0);
    std::vector<double> turns;
    if (touches_table) {
      // (Stood up on the table, any turn about its axis will do.)
      turns = StandUpTurnOrder();
    } else {
      const int n_sym = std::max(1, s_.symmetry_order);
      const int step = (n_sym + kMaxTurnsTried - 1) / kMaxTurnsTried;  // round fits: a sample of turns
      for (int k = 0; k < n_sym; k += step) turns.push_back(2 * M_PI * k / n_sym);
      const auto misfit = [&](double turn) {
        return -(X_WK_now.linear() * Eigen::AngleAxisd(turn, Vector3::UnitZ()) * Vector3::UnitX()).dot(x_start);
      };
      std::stable_sort(turns.begin(), turns.end(), [&](double a, double b) { return misfit(a) < misfit(b); });
    }
    const RobotModel& held = w_.robot();
    q_lifted_ = w_.q();
    const VectorX q_lo = robot_.PositionLower(), q_hi = robot_.PositionUpper();
    const std::vector<int> arm = robot_.ChainPositions(tool_);
    std::string ik_why, hit_why;
    // Every turn on the arm's own wrist branch first (the shorter swing), other branches where none works.
    for (int pass = 0; pass < 2 && !best_; ++pass) for (const double turn : turns) {
      prob.X_WK = {X_WK_now * Isometry3(Eigen::AngleAxisd(turn, Vector3::UnitZ()))};
      planning::KeypointAxisTerm ax;
      ax.axis_K = Vector3::UnitX();
      ax.target_W = x_start;
      prob.axes = {az, ax};
      const planning::KpamTargetResult target = planning::SolveKpamTarget(prob);
      if (!target.feasible) {
        ik_why = "kPAM target infeasible: " + target.detail;
        continue;
      }
      const Isometry3 X_WG_target = target.T * X_WG_lifted_;
      // Up first (a lying object by its length more: it swings down as it is turned upright).
      Isometry3 X_WG_up = X_WG_lifted_;
      X_WG_up.translation().z() =
          std::max(X_WG_lifted_.translation().z(), X_WG_target.translation().z()) + kAboveTargetM + extent_;
      Isometry3 X_WG_above = X_WG_target;
      X_WG_above.translation().z() += kAboveTargetM;
      const IkResult up = Ik(X_WG_up, q_lifted_, held, pass == 1);
      const IkResult above = Ik(X_WG_above, up.q, held, pass == 1);
      const IkResult final_q = Ik(X_WG_target, above.q, held, pass == 1);
      if (!up.converged || !above.converged || !final_q.converged) {
        ik_why = "no arm configuration for the kPAM target";
        continue;
      }
      Candidate c;
      c.turn = turn;
      c.q_up = WithFingers(up.q, fingers_, out_.finger_q);
      c.q_above = WithFingers(above.q, fingers_, out_.finger_q);
      c.q_target = WithFingers(final_q.q, fingers_, out_.finger_q);
      std::string hit = SegmentCollision(*scene_, q_lifted_, c.q_up, kNone);
      if (hit.empty()) hit = SegmentCollision(*scene_, c.q_up, c.q_above, kNone);
      if (hit.empty()) hit = SegmentCollision(*scene_, c.q_above, c.q_target, touches_table ? kTable : kNone);
      if (!hit.empty()) {
        hit_why = hit;
        continue;
      }
      c.margin = 1e9;
      for (int i : arm) c.margin = std::min({c.margin, c.q_target[i] - q_lo[i], q_hi[i] - c.q_target[i]});
      if (!best_ || c.margin > best_->margin) best_ = c;
      if (touches_table) break;  // (stood up: the smallest turn that works)
    }
    if (!best_) {
      // A path that collides is the nearer miss: the arm could reach the start, not safely.
      return Fail(hit_why.empty() ? Failure::kIkFailed : Failure::kCollisionInTransit,
                  (touches_table ? "standing it up: " : "") + (hit_why.empty() ? ik_why : hit_why));
    }
    return true;
  }

  // A lying object, held at its end (Grasp, Lift), is stood up on the table where its keypoint
  // was detected — the keypoint turned as at the closed-loop start (a peg's tip down, its x along
  // the start's, or the nearest of kStandUpTurns turns about its z whose path is free: the pick
  // that follows then needs no more turn than a standing object drawn so), kStandUpClearanceM
  // above the table — along a path planned and checked as the
  // transfer's (PlanPathTo), let go there, and the arm goes home; the object settles, and the
  // pick begins again from the look on a new planning scene (the cloud held in the old one is
  // gone). Held at its end, across its axis, an object turns in the pads under the insertion's
  // contact forces; stood up, it is grasped as a standing pick grasps it.
  bool Regrasp() {
    Isometry3 X_WK_place = Isometry3::Identity();
    X_WK_place.linear() = s_.X_WK_start_est.linear();
    X_WK_place.translation() << det_.X_WK.translation().x(), det_.X_WK.translation().y(), kStandUpClearanceM;
    if (!PlanPathTo(X_WK_place, true)) return false;
    MoveJoints(w_, q_lifted_, best_->q_up, 0.8, 0.0, s_.grip_force_N, fingers_);
    MoveJoints(w_, best_->q_up, best_->q_above, 1.5, 0.1, s_.grip_force_N, fingers_);
    MoveJoints(w_, best_->q_above, best_->q_target, 1.0, 0.3, s_.grip_force_N, fingers_);
    if (!BothFingersTouch(true)) return Fail(Failure::kObjectDropped, "the object slipped out of the hand as it was stood up");
    // Let go: the fingers open to the grasp's opening, then the hand goes up and home.
    const VectorX q_down = w_.q();
    w_.SetHeldBody(-1);
    out_.regrasped = true;  // (stood up and let go, whatever happens next)
    w_.SetJointModes(std::vector<JointMode>(n_, JointMode::kPosition));
    const VectorX q_open = WithFingers(q_down, fingers_, grasp_opening_);
    MoveJoints(w_, q_down, q_open, 0.4, 0.3);
    // Back along the approach (G's z, level now) clear of it, up to home's height (or kLeaveUpM, where
    // the level hand cannot go so high), then home: a joint-space swing from beside the object would
    // sweep the fingers through it. (Less far back where the arm cannot reach so far; at last straight up.)
    IkResult back, high;
    for (const double d : {kLeaveBackM, 0.6 * kLeaveBackM, 0.3 * kLeaveBackM, 0.0}) {  // (0: straight up)
      Isometry3 X_WG_back = FkTool(q_open);
      X_WG_back.translation() -= d * X_WG_back.linear().col(2);
      back = Ik(X_WG_back, q_open, robot_);
      const double z_back = X_WG_back.translation().z(), z_home = FkTool(q_home_).translation().z();
      for (const double z : {std::max(z_back, z_home), std::min(std::max(z_back, z_home), z_back + kLeaveUpM)}) {
        Isometry3 X_WG_high = X_WG_back;
        X_WG_high.translation().z() = z;
        high = Ik(X_WG_high, back.q, robot_);
        if (high.converged) break;
      }
      if (back.converged && high.converged) break;
    }
    if (!back.converged || !high.converged) return Fail(Failure::kIkFailed, "no configuration to leave the stood-up object");
    const VectorX q_back = WithFingers(back.q, fingers_, grasp_opening_), q_high = WithFingers(high.q, fingers_, grasp_opening_);
    MoveJoints(w_, q_open, q_back, 0.6, 0.0);
    MoveJoints(w_, q_back, q_high, 0.8, 0.0);
    MoveJoints(w_, q_high, q_home_, 1.0, 0.1);
    for (double t = 0; t < s_.settle_s; t += s_.sim.time_step_s) w_.Step();  // the object settles
    // The pick from the look again.
    scene_ = NewScene(robot_, s_);
    scene_object_ = scene_volume_ = -1;
    cloud_.clear();
    extent_ = 0;
    best_.reset();
    out_.X_GK_est = Isometry3::Identity();
    // (The second look's detection replaces the first's; should it fail, the first's is not kept.)
    det_ = KeypointDetection{};
    out_.X_WK_detected.reset();
    out_.detection_error_rad = 0;
    return true;
  }

  // The planned path: up, across to above the start, down onto it.
  // Held by the fingers, the grasp at the start is where the object ended up in the hand (or it
  // fell out on the way).
  bool Transfer() {
    const double grip = s_.held_by_fingers ? s_.grip_force_N : 0.0;
    MoveJoints(w_, q_lifted_, best_->q_up, 0.8, 0.0, grip, fingers_);
    MoveJoints(w_, best_->q_up, best_->q_above, 1.5, 0.1, grip, fingers_);
    MoveJoints(w_, best_->q_above, best_->q_target, 1.0, 0.3, grip, fingers_);
    out_.q_end = w_.q();
    if (!s_.held_by_fingers) return true;
    if (!BothFingersTouch(true)) return Fail(Failure::kObjectDropped, "the object slipped out of the hand in transit");
    out_.X_GO = FkTool(out_.q_end).inverse() * w_.BodyPose(object_);
    out_.finger_q = 0;
    for (int i : fingers_) out_.finger_q += 0.5 * out_.q_end[i];
    return true;
  }

  struct Candidate {
    double turn = 0, margin = -1e9;
    VectorX q_up, q_above, q_target;
  };

  const RobotModel& robot_;
  const PickSetup& s_;
  sim::World w_;
  std::unique_ptr<sim::World> scene_;  // the planning scene: what the method perceives (see pick.h)
  int object_ = -1;
  int scene_object_ = -1, scene_volume_ = -1;
  Isometry3 X_W_volume_ = Isometry3::Identity();  // the perceived volume's frame when it was seen
  const int tool_;
  const std::vector<int> fingers_;
  const int n_;
  Rng rng_;  // camera noise and the detector's draws
  PickOutcome out_;
  VectorX q_home_, q_closed_, q_lifted_;
  std::vector<Vector3> cloud_;   // the object's points seen from the views, in W
  KeypointDetection det_;
  double extent_ = 0;            // a lying object's length along its axis, from the cloud
  double grasp_opening_ = 0;     // each finger's opening as the grasp approached
  Isometry3 X_WG_grasp_ = Isometry3::Identity(), X_WG_lifted_ = Isometry3::Identity();
  std::optional<Candidate> best_;
};

}  // namespace

// kStandUpTurns turns in [0, 2π), the smallest first (the object ends turned by −turn from the goal).
// Not the fit's symmetric turns first (a square's 90° before its 45°): 9 of the lying tuning draws'
// 20 closed-loop trials failed so, against 8; the standing pick that follows relabels the turn.
std::vector<double> StandUpTurnOrder() {
  std::vector<double> turns;
  for (int k = 0; k < kStandUpTurns; ++k) turns.push_back(2 * M_PI * k / kStandUpTurns);
  const auto size = [](double turn) { return std::abs(std::remainder(turn, 2 * M_PI)); };
  std::stable_sort(turns.begin(), turns.end(), [&](double a, double b) { return size(a) < size(b); });
  return turns;
}

PickOutcome RunPickAndPlace(const RobotModel& robot, const PickSetup& s) {
  KPAM2_DEMAND(s.object && s.fixture && s.detector, "pick setup without objects or detector");
  return Pick(robot, s).Run();
}

// The pick of a trial that starts on the table: the object's pose drawn from the start region on
// its own stream of the trial seed (the grasped-start draws stay as they were), its keypoint
// detected by the scenario's detector.
PickOutcome RunScenarioPick(const Scenario& s, const InstanceObjects& inst, const RobotModel& robot,
                            const std::string& held_keypoint, int symmetry_order, const Isometry3& X_WH,
                            const Isometry3& X_WH_est, const Isometry3& X_WK_start_est, const TrialDraws& d) {
  Rng rng(StreamSeed(d.seed, Stream::kPickPlacement));
  const auto draw = [&](const Range& r) { return r.lo + (r.hi - r.lo) * rng.Uniform01(); };  // (always one draw)
  const double x = draw(s.start.x_m), y = draw(s.start.y_m), yaw = draw(s.start.yaw_rad);
  PickSetup p;
  p.object = &inst.held;
  p.fixture = &inst.fixture;
  p.held_keypoint = held_keypoint;
  // The resting face, when there is a choice, and a lying object's turn about its axis: drawn after
  // the rest (a standing-only scenario draws what it drew before).
  const std::vector<std::string>& faces = s.start.faces;
  const std::string face =
      faces.size() == 1 ? faces[0] : faces[std::min(faces.size() - 1, static_cast<size_t>(rng.Uniform01() * faces.size()))];
  if (face == "lying") {
    // On its side: the axis (O's z, from the tip) horizontal along the yaw, turned about it by a
    // random angle, the lowest point 1 mm up; it rolls onto a face as it settles.
    const double roll = 2 * M_PI * rng.Uniform01();
    p.X_WO_table.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(-M_PI / 2, Vector3::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(roll, Vector3::UnitZ()).toRotationMatrix();
    p.X_WO_table.translation() = Vector3(x, y, 0);
    p.X_WO_table.translation().z() = 0.001 - LowestPoint(inst.held, p.X_WO_table);
    p.settle_s = kSettleLying_s;
  } else {
    // Standing on its held keypoint's face (a peg's tip, a brick's bottom, an eraser's pad), 1 mm
    // up; it settles.
    p.X_WO_table.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix() *
                            Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
    p.X_WO_table.translation() = Vector3(x, y, 0.001);
  }
  p.X_WH = X_WH;
  p.X_WH_est = X_WH_est;
  p.X_WK_start_est = X_WK_start_est;
  p.symmetry_order = symmetry_order;
  p.look_at_W = Vector3(0.5 * (s.start.x_m.lo + s.start.x_m.hi), 0.5 * (s.start.y_m.lo + s.start.y_m.hi), 0.03);
  p.views = s.start.views;
  p.view_distance_m = s.start.view_distance_m;
  p.camera.noise = s.pose_6dof.noise;
  p.grip_force_N = s.start.grip_force_N;
  p.held_by_fingers = s.hold.mode == "fingers";
  p.regrasp_lying = s.start.lying_pick == "regrasp";
  // The squeeze of a light part between the fingers needs a converged contact solve: at the
  // trials' 20 iterations a 3 g brick turned by up to 16° in the hand or was pushed out (with
  // 200: under 1.5° over 18 LEGO picks); the solve stops early at the residual threshold.
  p.sim = s.sim;
  p.sim.solver_iterations = std::max(p.sim.solver_iterations, kPickSolverIterations);
  p.seed = StreamSeed(d.seed, Stream::kPickPerception);
  const std::unique_ptr<KeypointDetector> detector = MakeStartDetector(s.start);
  p.detector = detector.get();
  return RunPickAndPlace(robot, p);
}

}  // namespace kpam2::experiment
