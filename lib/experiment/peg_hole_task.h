// The peg-hole task's trial lifecycle (ManiSkill-style: load the scene, initialise from the trial's
// draws, step, evaluate). The method under test is an Agent; the task never asks which one.
//
// Ground truth (the true grasp X_GO and the true hole pose X_WH) builds the world and scores the
// trial; the agent sees only the perceived keypoints (X_GK_est, X_WH_est) tracked by kinematics
// and the wrist sensor re-expressed at the perceived keypoint.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "agent/agent.h"
#include "control/torque_controller.h"
#include "experiment/trial_record.h"
#include "objects/object_instance.h"
#include "sensing/ft_sensor.h"
#include "sim/world.h"

namespace kpam2::experiment {

// What a method's perception of the grasped keypoint returns when it looks at the scene (the pose
// baseline: images and registration) instead of taking the keypoint detection as it is.
struct GraspedEstimate {
  bool ok = false;
  std::string detail;                      // why there is no estimate
  Isometry3 X_GK = Isometry3::Identity();  // the keypoint the method acts on
  double fitness = 0, rmse_m = 0;          // of the registration
  int points = 0;                          // observed points it used
};
// Called once with the world at the start configuration of the detection, the grasped object's
// robot link, the gripper pose from kinematics and the detected keypoint; never sees the truth.
using GraspedEstimator = std::function<GraspedEstimate(const sim::World& world, int object_link, const Isometry3& X_WG,
                                                       const Isometry3& X_GK_detected)>;

// What one control step saw and did: the agent's input and output and the raw wrist reading.
struct StepRecord {
  double t_s = 0;                      // trial time at the start of the step
  const AgentInput* input = nullptr;   // keypoints and wrench at K, in N / K
  const AgentOutput* output = nullptr; // the command, in N
  Vector6 F_S_S = Vector6::Zero();     // the wrist sensor's reading [τ; f] at S, in S
};

// How the end state is judged: the peg's depth in the hole (peg-hole, USB), or where a LEGO brick
// sits on the baseplate's studs (lego_task.h).
enum class Scoring { kInsertion, kBrickOnStuds };

// The insertion-type tasks (peg-hole, USB port, LEGO) share this trial: a held object whose
// keypoint goes onto a fixture's keypoint. The names below are the peg-hole's; LEGO uses
// brick_bottom / stud_target.
struct PegHoleTrialSetup {
  const objects::ObjectInstance* peg = nullptr;   // the held object
  const objects::ObjectInstance* hole = nullptr;  // the fixture
  std::string held_keypoint = "peg_end";
  std::string fixture_keypoint = "hole_top";
  Scoring scoring = Scoring::kInsertion;
  double finger_opening_m = 0;                 // each finger's joint position (0: closed, inside the handle)
  VectorX q_seed;                              // non-empty: the start is solved from here (the pick's end)
  Isometry3 X_GO = Isometry3::Identity();      // true grasp: the peg frame O in the tool frame G
  Isometry3 X_WH = Isometry3::Identity();      // true hole frame (= hole_top) in W
  Isometry3 X_GK_est = Isometry3::Identity();  // perceived peg_end in G (one noisy detection)
  Isometry3 X_WH_est = Isometry3::Identity();  // perceived hole_top in W (one noisy detection)
  double approach_height_m = 0.03;             // start: perceived peg_end this far above perceived hole_top
  double time_limit_s = 20.0;
  double success_depth_m = 0.015;
  double force_limit_N = 50.0;
  double clearance_m = 0.0002;
  sim::WorldParams sim;
  TorqueControllerParams controller;
  FtSensorParams sensor;
  std::uint64_t sensor_seed = 0;
  // Called after every control step (for logs; nothing flows back into the trial).
  std::function<void(const sim::World& world, const struct StepRecord& step)> on_step;
  double frame_period_s = 0;  // > 0: the FrameHook gets a "frame" call this often (video)
  // Empty: the method acts on the detection X_GK_est. Set: on what this returns.
  GraspedEstimator estimate_grasped;
};

// What the task measured; the runner adds ids and draws to make a TrialRecord.
struct PegHoleOutcome {
  bool success = false;
  Failure failure = Failure::kNone;
  std::string detail;
  double final_depth_m = 0;
  double final_lateral_m = 0;
  double peak_force_N = 0;
  double peak_penetration_m = 0;
  double sim_time_s = 0;
  std::string last_phase;
  Isometry3 X_GK_used = Isometry3::Identity();  // the peg_end estimate the method acted on
  std::optional<GraspedEstimate> estimate;        // when the setup had an estimator
  // Wall-clock time spent inside World::Step and in the whole trial (s): for timing.jsonl and the
  // harness-overhead benchmark, never for trials.jsonl.
  double physics_wall_s = 0;
  double trial_wall_s = 0;
  long steps = 0;
};

// Called with the world at the trial's key moments — which = "first" (the start), "contact" (the
// first step with a contact force on the tool side above 0.5 N), "last" (the end) — and, when the
// setup's frame_period_s > 0, with which = "frame" every frame_period_s of simulated time, for
// videos. Renders only: nothing flows back into the trial.
using FrameHook = std::function<void(const sim::World& world, const char* which)>;

// The closed-loop start (paper Sec. III-A): the held keypoint upright over the perceived fixture
// keypoint X_WH_est (its z against the fixture's, its x along it), approach_height_m above it.
Isometry3 PegStartPose(const Isometry3& X_WH_est, double approach_height_m);

PegHoleOutcome RunPegHoleTrial(const RobotModel& robot, const PegHoleTrialSetup& setup, Agent& agent,
                               const FrameHook& hook = {});

// Builds the scene of a trial (table, hole at X_WH, peg attached at X_GO) with the arm at `q`.
// Exposed for tests and renders.
struct PegHoleScene {
  int hole_body = -1;
  int peg_body = -1;
};
PegHoleScene BuildPegHoleScene(sim::World& world, const PegHoleTrialSetup& setup);

}  // namespace kpam2::experiment
