// A task (paper Table I: one row): everything that is particular to it, behind one interface, so
// that the runner and the generic trial (tasks/trial.h) never ask which task they run. The model
// is ManiSkill's task classes (load the scene, initialise an episode from its seed, evaluate) and
// Drake's one-struct-per-concern scenarios:
//   the scenario side (TaskFormat): its id, catalog, own blocks and checks;
//   the objects: an instance of its category and its fixture, built from the scenario;
//   the methods: the agent each method name stands for, the pose baseline's template;
//   a trial: the fixture's pose from the draws, the closed-loop start, the scene, the steps and
//   the outcome decided from what Bullet did, and its own record fields;
//   renders: where a photographer's camera stands; the pick: how the fit repeats about the axis.
// One folder per task under lib/tasks/; tasks/registry.h is the only list of them.
//
// Frames (common/notation.h): G the gripper (tool) frame, O the held object, K its keypoint, F the
// fixture's keypoint frame (hole_top, stud_target, board_edge), W the world.
#pragma once

#include <memory>
#include <string>

#include "agent/agent.h"
#include "objects/object_instance.h"
#include "results/trial_record.h"
#include "scenario/draws.h"
#include "scenario/task_format.h"
#include "tasks/common/trial_setup.h"

namespace kpam2 {
class PoseKeypointEstimator;
class RobotModel;
}  // namespace kpam2

namespace kpam2::experiment {

// An instance of the task's category and its fixture (a peg and its hole, a USB drive and its
// port, a brick and its baseplate, an eraser and the whiteboard), with their files (OBJ meshes,
// keypoint files) in the run's objects directory.
struct InstanceObjects {
  objects::ObjectInstance held;     // the object in the hand
  objects::ObjectInstance fixture;  // what it goes onto
  bool tuned_on = false;
};

// Where a photographer's camera looks at a trial from, in the frame H of Task::ViewFrame (see
// TrialRenderHook).
struct TaskView {
  Vector3 target_H = Vector3(0, 0, 0.05);        // what the camera looks at
  Vector3 eye_H = Vector3(0.22, -0.28, 0.20);    // where it is
  double fov_y_deg = 40;                         // vertical field of view, degrees
};

// A trial as the generic trial hands it to its task: the scenario and draws, the instance, the
// frames (the truth builds the world and scores; the perceived ones are all the method sees), the
// settings the loop shares, and the render hook.
struct TaskTrial {
  const Scenario* scenario = nullptr;
  const InstanceObjects* instance = nullptr;
  const TrialDraws* draws = nullptr;
  TrialCommon common;                          // X_GO, X_GK_est, limits, sensor, logs, estimator, start seed
  Isometry3 X_WF = Isometry3::Identity();      // the fixture keypoint, true
  Isometry3 X_WF_est = Isometry3::Identity();  // … as perceived (one noisy detection)
};

// The agent parameters of built-in `method` in `s` (MethodSpec::params; empty: the defaults).
inline const std::vector<std::pair<std::string, double>>& MethodParams(const Scenario& s, const std::string& method) {
  static const std::vector<std::pair<std::string, double>> kNone;
  for (const MethodSpec& m : s.methods)
    if (m.name == method && !m.agent) return m.params;
  return kNone;
}

class Task : public TaskFormat {
 public:
  // Its row in the paper's Table I ("Printed peg-hole") and that row's position (0 first).
  virtual std::string title() const = 0;
  virtual int table_row() const = 0;
  // The held object's keypoint and the fixture's (e.g. "peg_end", "hole_top").
  virtual std::string held_keypoint() const = 0;
  virtual std::string fixture_keypoint() const = 0;

  // The instance of `spec` and its fixture, files written to objects_out.
  virtual InstanceObjects BuildInstance(const Scenario& s, const InstanceSpec& spec,
                                        const std::string& objects_out) const = 0;
  // The agent `method` stands for, on this trial (the draws: a method's own perception of the
  // object, e.g. the wiping pad's width). `pose_estimate`: the method acts on the pose baseline's
  // estimate. Throws InputError for an unknown method.
  virtual std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& s, const InstanceObjects& inst,
                                           const TrialDraws& d, bool pose_estimate) const = 0;
  // The pose baseline's category template (pose_6dof's "template" from the task's catalog),
  // files written to objects_out.
  virtual objects::ObjectInstance BuildTemplate(const Scenario& s, const std::string& objects_out) const = 0;

  // The fixture keypoint's true frame in W for the draws (the fixture body's frame is it).
  virtual Isometry3 FixturePose(const Scenario& s, const InstanceObjects& inst, const TrialDraws& d) const = 0;
  // The closed-loop start: where the perceived held keypoint goes, from the perceived fixture.
  virtual Isometry3 StartPose(const Scenario& s, const Isometry3& X_WF_est) const = 0;
  // Each finger's joint position holding the instance (0: closed, inside a handle).
  virtual double FingerOpening(const InstanceObjects& inst) const { return 0; }
  // The fit repeats every 360°/n about the held keypoint's z (the pick may relabel K so).
  virtual int SymmetryOrder(const InstanceObjects& inst) const { return 1; }

  // Loads the scene, places the arm at the start, runs the closed loop and decides the outcome
  // from the simulated state; writes the outcome and the task's own fields (depth, coverage,
  // penetration flag, …) into `r`. Throws only for a broken setup (the generic trial records it).
  virtual TrialOutcome Run(const TaskTrial& t, const RobotModel& robot, Agent& agent, const FrameHook& hook,
                           TrialRecord* r) const = 0;

  // Renders: the camera in its frame H, and H in W for the draws (turned with the fixture or kept
  // in W's axes, as suits the view).
  virtual TaskView View() const { return {}; }
  virtual Isometry3 ViewFrame(const Scenario& s, const TrialDraws& d) const = 0;
};

}  // namespace kpam2::experiment
