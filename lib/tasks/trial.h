// The generic trial (used by the runner, run/runner.h): one trial of any task from a scenario's
// draws — the frames from the draws or the pick, the method's agent and perception, the task's run
// (tasks/task.h) — into its record; the render hook; what a method's perception is made of.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "results/trial_record.h"
#include "scenario/draws.h"
#include "tasks/common/trial_setup.h"
#include "tasks/task.h"

namespace kpam2 {
class PoseKeypointEstimator;
}

namespace kpam2::experiment {

// The instance of `spec` and its fixture for the scenario's task, files in objects_out.
InstanceObjects BuildInstanceObjects(const Scenario& scenario, const InstanceSpec& spec, const std::string& objects_out);

// The perception a method uses for the grasped keypoint instead of the detection (pose_6dof: the
// task's template registered to depth images), built once per run with its files in objects_out;
// null for the keypoint methods.
std::shared_ptr<const PoseKeypointEstimator> MakeGraspedEstimator(const std::string& method, const Scenario& scenario,
                                                                  const std::string& objects_out);

// The camera of a task's renders (Task::View).
TaskView DefaultTaskView(const std::string& task);

// Renders into `dir`: keyframes as <stem>_first/_contact/_last.png and, for "frame" calls, the
// video <stem>.mp4 at `fps`. X_WH: the frame the camera `view` is given in (Task::ViewFrame).
FrameHook TrialRenderHook(const std::string& dir, double fps, const std::string& stem, const Isometry3& X_WH,
                          const TaskView& view = {});

// The part of a trial's record that comes from its draws alone (before it runs).
TrialRecord DrawnRecord(const Scenario& s, const InstanceObjects& inst, const std::string& method, const TrialDraws& d);

// Test-only faults (KPAM2_INJECT_FAULT, see run/runner.h): the agent of a named trial fails at its
// first step.
enum class InjectedFault { kSegv, kAbort, kKill, kThrow };
// The faults KPAM2_INJECT_FAULT asks for, by trial id; `value` is the variable's value (null or
// empty: none). Throws InputError on a malformed value.
std::map<std::string, InjectedFault> ParseInjectedFaults(const char* value);

// One trial of `method` on the draws `d` (see trial.cc): never throws for a failure inside the
// trial, which becomes Failure::kError with the message. `estimator`: the method's perception of
// the grasped keypoint, or null (the detection); `fault`: test-only injected fault, or null;
// `log_path`: a per-step CSV (TrialLog), or empty; frame_period_s > 0: "frame" hook calls.
TrialRecord RunOneTrial(const Scenario& s, const InstanceObjects& inst, const RobotModel& robot, const std::string& method,
                        const PoseKeypointEstimator* estimator, const TrialDraws& d, const FrameHook& hook,
                        const InjectedFault* fault, const std::string& log_path, int log_every,
                        double frame_period_s, double* physics_s);

}  // namespace kpam2::experiment
