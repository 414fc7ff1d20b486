#include "experiment/peg_hole_task.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "common/error.h"
#include "experiment/lego_task.h"
#include "objects/lego.h"
#include "experiment/task_common.h"
#include "perception/kinematic_tracker.h"
#include "robot/kinematics.h"
#include "sim/robot_io.h"

namespace kpam2::experiment {
namespace {

constexpr double kForceWindow_s = 0.010;   // force limits are judged on a 10 ms mean
constexpr double kPayloadId_s = 0.10;      // payload identification at rest before the trial
constexpr double kJointLimitMargin = 0.005;  // rad: touching a limit this closely is a failure
constexpr double kHoldAfterDone_s = 0.3;
constexpr double kContactFrameN = 0.5;       // the "contact" keyframe: first tool-side contact above this

// Radius of the largest circle inside the section polygon about its origin (the apothem).
double Inradius(const std::vector<Eigen::Vector2d>& poly) {
  double r = 1e9;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    const Eigen::Vector2d n(e.y(), -e.x());
    r = std::min(r, std::abs(n.dot(a)));
  }
  return poly.empty() ? 0.0 : r;
}

}  // namespace

PegHoleScene BuildPegHoleScene(sim::World& world, const PegHoleTrialSetup& s) {
  PegHoleScene scene;
  world.AddBody(TableBody());
  scene.hole_body = world.AddBody(FromInstance(*s.hole, s.X_WH));
  scene.peg_body = world.AddBody(FromInstance(*s.peg, Isometry3(Eigen::Translation3d(0, 1.5, 1.0))));
  world.AttachBody(scene.peg_body, ArmFrames{}.tool_link, s.X_GO);
  return scene;
}

Isometry3 PegStartPose(const Isometry3& X_WH_est, double approach_height_m) {
  Isometry3 X_HK_start = Isometry3::Identity();
  X_HK_start.linear() = Eigen::AngleAxisd(M_PI, Vector3::UnitX()).toRotationMatrix();
  X_HK_start.translation() = Vector3(0, 0, approach_height_m);
  return X_WH_est * X_HK_start;
}

PegHoleOutcome RunPegHoleTrial(const RobotModel& robot, const PegHoleTrialSetup& s, Agent& agent,
                               const FrameHook& hook) {
  KPAM2_DEMAND(s.peg && s.hole, "trial setup without objects");
  PegHoleOutcome out;
  out.X_GK_used = s.X_GK_est;
  using Clock = std::chrono::steady_clock;
  const auto trial_start = Clock::now();
  sim::World world(robot, Isometry3::Identity(), s.sim);
  BuildPegHoleScene(world, s);  // the bodies are found by name below
  const RobotModel& mw = world.robot();  // with the peg attached: the physics, not the controller
  const int tool = mw.LinkIndex(ArmFrames{}.tool_link);
  const int peg_link = mw.LinkIndex(s.peg->name);
  const int sensor = world.sensor_link();
  const double dt = s.sim.time_step_s;
  const double g = -s.sim.gravity_W.z();

  // Start: the perceived peg_end above the perceived hole_top, upright relative to it.
  const Isometry3 X_WK_start = PegStartPose(s.X_WH_est, s.approach_height_m);
  VectorX seed = VectorX::Zero(robot.num_positions());
  seed[1] = 0.5;
  seed[3] = -1.6;
  seed[5] = 1.0;
  seed[0] = std::atan2(X_WK_start.translation().y(), X_WK_start.translation().x());
  if (s.q_seed.size() == seed.size()) seed = s.q_seed;
  for (const std::string& finger : ArmFrames{}.finger_joints) {
    for (size_t j = 0; j < robot.links().size(); ++j) {
      const Link& l = robot.links()[j];
      if (l.joint_name == finger && l.q_index >= 0) seed[l.q_index] = s.finger_opening_m;
    }
  }
  Isometry3 X_GK_est = s.X_GK_est;
  IkResult ik = SolveInverseKinematics(robot, Isometry3::Identity(), robot.LinkIndex(ArmFrames{}.tool_link), X_GK_est,
                                       X_WK_start, seed, 400);
  if (!ik.converged) {
    out.failure = Failure::kJointLimit;
    out.detail = "no start configuration within the joint limits";
    return out;
  }
  world.SetRobotState(ik.q, VectorX::Zero(robot.num_positions()));
  if (s.estimate_grasped) {
    // The method looks at the grasped peg from here and acts on its own estimate: the start is
    // solved again so that the estimated peg_end is above the perceived hole.
    const Isometry3 X_WG = CalcLinkPoses(robot, Isometry3::Identity(), ik.q)[robot.LinkIndex(ArmFrames{}.tool_link)];
    out.estimate = s.estimate_grasped(world, peg_link, X_WG, X_GK_est);
    if (!out.estimate->ok) {
      out.failure = Failure::kRegistrationFailed;
      out.detail = out.estimate->detail;
      return out;
    }
    X_GK_est = out.estimate->X_GK;
    ik = SolveInverseKinematics(robot, Isometry3::Identity(), robot.LinkIndex(ArmFrames{}.tool_link), X_GK_est,
                                X_WK_start, ik.q, 400);
    if (!ik.converged) {
      out.failure = Failure::kJointLimit;
      out.detail = "no start configuration within the joint limits for the estimate";
      return out;
    }
    world.SetRobotState(ik.q, VectorX::Zero(robot.num_positions()));
  }
  out.X_GK_used = X_GK_est;
  if (hook) hook(world, "first");

  // Payload identification, as a robot integrator does: hold still, read the wrist sensor, and
  // take the mass and the centre of mass (across the tool axis) of what is below the sensor minus
  // the gripper's own. The controller's model gets that payload; it never sees the true peg.
  const int n = robot.num_positions();
  world.SetJointModes(std::vector<JointMode>(n, JointMode::kPosition));
  world.SetJointCommand(ik.q);
  std::mt19937_64 sensor_rng(s.sensor_seed);
  FtSensorState sensor_state;
  Vector6 F_sum = Vector6::Zero();
  int f_count = 0;
  try {
    for (double t = 0; t < kPayloadId_s; t += dt) {
      world.Step();
      F_sum += MeasureWrench(s.sensor, world.CalcSensorWrench(), dt, sensor_rng, sensor_state);
      ++f_count;
    }
  } catch (const sim::SimulationDiverged& e) {
    out.failure = Failure::kSimDiverged;
    out.detail = e.what();
    return out;
  }
  const Vector6 F_rest_S = F_sum / f_count;
  const RobotModel controller_model = IdentifyPayload(robot, ik.q, F_rest_S, X_GK_est, g);

  const KinematicKeypointTracker perception(tool, sensor, s.held_keypoint, X_GK_est, {{s.fixture_keypoint, s.X_WH_est}});
  const TorqueController controller(s.controller);
  const AttachedFrame K{tool, X_GK_est};
  const Isometry3 X_NW = s.X_WH_est.inverse();
  const VectorX q_lo = robot.PositionLower(), q_hi = robot.PositionUpper();
  const std::vector<int> arm = robot.ChainPositions(tool);

  std::deque<double> window;
  double window_sum = 0;
  const size_t window_n = std::max<size_t>(1, static_cast<size_t>(std::lround(kForceWindow_s / dt)));
  double done_at = -1;
  const double t_start = world.time_s();
  bool contact_seen = false;
  double next_frame_s = 0;
  try {
    while (world.time_s() - t_start < s.time_limit_s) {
      SensorReadings r;
      r.time_s = world.time_s() - t_start;
      r.robot = sim::MeasureRobotState(world);
      r.F_S_S = MeasureWrench(s.sensor, world.CalcSensorWrench(), dt, sensor_rng, sensor_state);
      const PerceivedKeypoints p = perception.Calc(robot, r);
      AgentInput in;
      in.time_s = r.time_s;
      in.dt_s = dt;
      for (const auto& k : p.keypoints) in.keypoints_N.push_back({k.name, X_NW * k.X_WK});
      in.F_K_K = p.F_K_K;
      const AgentOutput a = agent.Step(in);
      out.last_phase = a.phase;
      const KeypointCommand cmd_W = ToWorld(s.X_WH_est, a.command_N);
      RobotState rc = r.robot;
      rc.X_WL = CalcLinkPoses(controller_model, Isometry3::Identity(), rc.q);
      sim::ApplyJointCommand(world, controller.Calc(controller_model, rc, K, cmd_W, dt), ik.q);
      const auto step_start = Clock::now();
      world.Step();
      out.physics_wall_s += std::chrono::duration<double>(Clock::now() - step_start).count();
      ++out.steps;
      if (s.on_step) s.on_step(world, StepRecord{r.time_s, &in, &a, r.F_S_S});

      // What the physics did this step.
      // The net contact force on the tool side (peg and gripper), as the wrist sensor would see it.
      const double contact_N = Linear(world.tool_contact_wrench_W()).norm();
      window.push_back(contact_N);
      window_sum += contact_N;
      if (window.size() > window_n) {
        window_sum -= window.front();
        window.pop_front();
      }
      out.peak_force_N = std::max(out.peak_force_N, window_sum / window.size());
      if (hook) {
        if (!contact_seen && contact_N > kContactFrameN) {
          contact_seen = true;
          hook(world, "contact");
        }
        if (s.frame_period_s > 0 && world.time_s() - t_start >= next_frame_s) {
          next_frame_s += s.frame_period_s;
          hook(world, "frame");
        }
      }
      out.peak_penetration_m = std::max(out.peak_penetration_m, world.last_max_penetration_m());
      if (out.peak_force_N > s.force_limit_N) {
        out.failure = Failure::kForceLimit;
        break;
      }
      const VectorX q = world.q();
      bool at_limit = false;
      for (int i : arm) at_limit |= q[i] < q_lo[i] + kJointLimitMargin || q[i] > q_hi[i] - kJointLimitMargin;
      if (at_limit) {
        out.failure = Failure::kJointLimit;
        out.detail = JointAtLimit(robot, q, arm);
        break;
      }
      if (a.done && done_at < 0) done_at = world.time_s();
      if (done_at >= 0 && world.time_s() - done_at > kHoldAfterDone_s) break;
    }
  } catch (const sim::SimulationDiverged& e) {
    out.failure = Failure::kSimDiverged;
    out.detail = std::string(sim::ToString(e.reason())) + ": " + e.what();
  }
  out.sim_time_s = world.time_s() - t_start;
  out.trial_wall_s = std::chrono::duration<double>(Clock::now() - trial_start).count();

  // Score from the true state.
  const Isometry3 X_WK_true = world.CalcLinkPoseFromSim(peg_link) * s.peg->keypoints.at(s.held_keypoint);
  const Vector3 p_HK = s.X_WH.inverse() * X_WK_true.translation();
  out.final_depth_m = -p_HK.z();
  out.final_lateral_m = p_HK.head<2>().norm();
  if (s.scoring == Scoring::kBrickOnStuds) {
    if (out.failure == Failure::kSimDiverged) return out;
    if (hook) hook(world, "last");
    const BrickPlacement b = ClassifyBrickPlacement(s.X_WH.inverse() * X_WK_true, objects::kLegoPitchM);
    out.success = out.failure == Failure::kNone && b.success;
    if (out.failure == Failure::kNone) {
      out.failure = b.failure;
      out.detail = b.detail;
    } else if (out.detail.empty()) {
      out.detail = "brick state: " + (b.success ? std::string("seated") : b.detail);
    }
    return out;
  }
  const double opening = Inradius(s.hole->section_xy);
  const bool inside = out.final_lateral_m <= (opening > 0 ? opening : 1e9);
  if (out.failure == Failure::kSimDiverged) return out;
  if (hook) hook(world, "last");
  out.success = out.failure == Failure::kNone && out.final_depth_m >= s.success_depth_m && inside;
  if (out.success) return out;
  // Why it failed, from where the peg ended up.
  // No overlap: the tip's footprint and the opening are disjoint (the alignment error exceeded
  // both half-widths); otherwise a peg that did not enter collided with the fixture around it.
  Failure geometric;
  const auto keyed = s.hole->parameters.find("keyed");
  const Vector3 x_K_in_H = s.X_WH.linear().transpose() * X_WK_true.linear().col(0);
  if (keyed != s.hole->parameters.end() && keyed->second > 0 && x_K_in_H.x() < 0 && inside)
    geometric = Failure::kWrongWayRound;  // K's x against H's x: turned by more than 90°
  else if (out.final_depth_m > 0.001 && inside)
    geometric = Failure::kJam;
  else if (out.final_lateral_m > opening + Inradius(s.peg->section_xy))
    geometric = Failure::kNoOverlap;
  else
    geometric = Failure::kCollisionWithFixture;
  if (out.failure == Failure::kNone) {
    out.failure = geometric;
    if (done_at < 0) out.detail = "time limit reached";
  } else if (out.detail.empty()) {
    out.detail = "peg state: " + ToString(geometric);
  } else if (out.failure == Failure::kJointLimit) {
    out.detail += "; peg state: " + ToString(geometric);
  }
  return out;
}

}  // namespace kpam2::experiment
