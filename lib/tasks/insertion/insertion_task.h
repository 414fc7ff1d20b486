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
#include "tasks/common/trial_setup.h"
#include "objects/object_instance.h"
#include "sensing/ft_sensor.h"
#include "sim/world.h"

namespace kpam2::experiment {

// The insertion-type tasks (peg-hole, USB port, LEGO) share this trial: a held object whose
// keypoint goes onto a fixture's keypoint. The names below are the peg-hole's; LEGO uses
// brick_bottom / stud_target.
// How the end state is judged from the true held keypoint in the true fixture frame (X_HK):
// fills success and failure (LEGO: where the brick sits on the studs, lego_task.h). Empty: the
// peg's depth in the hole and why it did not get there.
struct PegHoleOutcome;
using EndScoring = std::function<void(const Isometry3& X_HK, bool agent_done, PegHoleOutcome* out)>;

struct PegHoleTrialSetup : TrialCommon {
  const objects::ObjectInstance* peg = nullptr;   // the held object
  const objects::ObjectInstance* hole = nullptr;  // the fixture
  std::string held_keypoint = "peg_end";
  std::string fixture_keypoint = "hole_top";
  EndScoring score_end;                        // empty: insertion depth (peg-hole, USB)
  Isometry3 X_WH = Isometry3::Identity();      // true hole frame (= hole_top) in W
  Isometry3 X_WH_est = Isometry3::Identity();  // perceived hole_top in W (one noisy detection)
  double success_depth_m = 0.015;
  double clearance_m = 0.0002;
};

// What the task measured; the runner adds ids and draws to make a TrialRecord.
struct PegHoleOutcome : TrialOutcome {
  double final_depth_m = 0;
  double final_lateral_m = 0;
};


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
