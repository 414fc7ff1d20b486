// What every task's trial is set up with and reports (the tasks add their own fields by deriving
// from these): the grasp and the perceived keypoint, the limits, the sensor, the hooks for logs
// and renders, and the outcome the physics decided. Nothing here reads the truth for the method.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "agent/agent.h"
#include "control/torque_controller.h"
#include "results/trial_record.h"
#include "sensing/ft_sensor.h"
#include "sim/world.h"

namespace kpam2::experiment {

// What a method's perception of the grasped keypoint returns when it looks at the scene (the pose
// baseline: images and registration; the keypoint methods' in-hand look, start.in_hand_look: images
// and the keypoint detector) instead of taking the keypoint detection as it is.
struct GraspedEstimate {
  bool ok = false;
  std::string detail;                      // why there is no estimate (or why the detection was kept)
  Isometry3 X_GK = Isometry3::Identity();  // the keypoint the method acts on
  double fitness = 0, rmse_m = 0;          // of the registration
  int points = 0;                          // observed points it used
};
// Called once with the world at the start configuration of the detection, the grasped object's
// body (welded or held), the gripper pose from kinematics and the detected keypoint; never sees
// the truth (but for the oracle keypoint detector, whose documented role that is).
using GraspedEstimator = std::function<GraspedEstimate(const sim::World& world, int object_body, const Isometry3& X_WG,
                                                       const Isometry3& X_GK_detected)>;

// What one control step saw and did: the agent's input and output and the raw wrist reading.
struct StepRecord {
  double t_s = 0;                      // trial time at the start of the step
  const AgentInput* input = nullptr;   // keypoints and wrench at K, in N / K
  const AgentOutput* output = nullptr; // the command, in N
  Vector6 F_S_S = Vector6::Zero();     // the wrist sensor's reading [τ; f] at S, in S
};

// Called with the world at the trial's key moments — which = "first" (the start), "contact" (the
// first step with a contact force on the tool side above 0.5 N), "last" (the end) — and, when the
// setup's frame_period_s > 0, with which = "frame" every frame_period_s of simulated time, for
// videos. Renders only: nothing flows back into the trial.
using FrameHook = std::function<void(const sim::World& world, const char* which)>;

// The part of a trial's setup that every task has.
struct TrialCommon {
  Isometry3 X_GO = Isometry3::Identity();      // true grasp: the object frame O in the tool frame G
  Isometry3 X_GK_est = Isometry3::Identity();  // perceived held keypoint in G (one noisy detection)
  double approach_height_m = 0.03;             // start: the perceived keypoint this far above the fixture's
  double finger_opening_m = 0;                 // each finger's joint position at the start (welded: 0 is
                                               // closed, inside the handle; held: just clear of the object)
  // How the object is held (Scenario::hold): by the fingers, each pressing with grip_force_N and
  // friction deciding whether it stays (PutInHand), or welded to the tool link.
  bool held_by_fingers = false;
  double grip_force_N = 40;
  // Held: the detection X_GK_est is truth × a drawn error of the grasp it was drawn for (c.X_GO),
  // carried over to where the object settled (a start in the hand); false when it is a real
  // detection that knows nothing of the grip (the pick's).
  bool detection_follows_grip = true;
  VectorX q_seed;                              // non-empty: the start is solved from here (the pick's end)
  double time_limit_s = 20.0;
  double force_limit_N = 50.0;
  sim::WorldParams sim;
  TorqueControllerParams controller;
  FtSensorParams sensor;
  std::uint64_t sensor_seed = 0;
  double control_period_s = 0;  // the loop's period (0: the world's time step); commands held between
  double command_delay_s = 0;   // from a command's computation to its application
  // Called after every control step (for logs; nothing flows back into the trial).
  std::function<void(const sim::World& world, const StepRecord& step)> on_step;
  double frame_period_s = 0;  // > 0: the FrameHook gets a "frame" call this often (video)
  // Empty: the method acts on the detection X_GK_est. Set: on what this returns.
  GraspedEstimator estimate_grasped;
};

// What every task's trial measured; the generic trial adds ids and draws to make a TrialRecord.
struct TrialOutcome {
  bool success = false;
  Failure failure = Failure::kNone;
  std::string detail;
  double peak_force_N = 0;
  double peak_penetration_m = 0;
  double free_motion_force_N = 0;  // TrialRecord's (when the loop started)
  double sim_time_s = 0;
  std::string last_phase;
  Isometry3 X_GK_used = Isometry3::Identity();  // the held keypoint estimate the method acted on
  std::optional<GraspedEstimate> estimate;      // when the setup had an estimator
  // Wall-clock time spent inside World::Step and in the whole trial (s): for timing.jsonl and the
  // harness-overhead benchmark, never for trials.jsonl.
  double physics_wall_s = 0;
  double trial_wall_s = 0;
  long steps = 0;
  ContactProfile contact_profile;  // the readings from first contact (scoring only)
  // The held object in the hand (TrialRecord's fields of the same names; 0 when welded).
  double grasp_settle_m = 0, grasp_settle_rad = 0;
  double grasp_slip_m = 0, grasp_slip_rad = 0;
  bool slip_measured = false;           // the loop ended without the world diverging
  std::optional<Isometry3> X_GO_start;  // the true grasp as the closed loop started (when it did)
};

}  // namespace kpam2::experiment
