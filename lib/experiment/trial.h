// One trial from a scenario's draws (internal to kpam2_experiment, used by the runner): its
// record, its render hook. The runner (runner.h) runs many of them, in threads or processes.
#pragma once

#include <string>

#include "experiment/draws.h"
#include "experiment/peg_hole_task.h"
#include "experiment/runner.h"
#include "experiment/trial_record.h"

namespace kpam2 {
class PoseKeypointEstimator;
}

namespace kpam2::experiment {

using InstancePair = InstanceObjects;

// Renders into `dir`: keyframes as <stem>_first/_contact/_last.png and, for "frame" calls, the
// video <stem>.mp4 at `fps`. X_WH: the fixture, which the camera looks at (`view`, in its frame).
struct TaskView {
  Vector3 target_H = Vector3(0, 0, 0.05);        // what the camera looks at
  Vector3 eye_H = Vector3(0.22, -0.28, 0.20);    // where it is
  bool turns_with_fixture = false;               // false: X_WH's rotation is ignored (eye in W's axes)
  double fov_y_deg = 40;                         // vertical field of view, degrees
};
TaskView DefaultTaskView(const std::string& task);
FrameHook TrialRenderHook(const std::string& dir, double fps, const std::string& stem, const Isometry3& X_WH,
                          const TaskView& view = {});

// What a trial's renders look at: the fixture's top (peg tasks), the strip's middle (wiping).
Isometry3 RenderTarget(const Scenario& s, const TrialDraws& d);

// The part of a trial's record that comes from its draws alone (before it runs).
TrialRecord DrawnRecord(const Scenario& s, const InstancePair& inst, const std::string& method, const TrialDraws& d);

// One trial of `method` on the draws `d` (see trial.cc): never throws for a failure inside the
// trial, which becomes Failure::kError with the message. `estimator`: the method's perception of
// the grasped keypoint, or null (the detection); `fault`: test-only injected fault, or null;
// `log_path`: a per-step CSV (TrialLog), or empty; frame_period_s > 0: "frame" hook calls.
TrialRecord RunOneTrial(const Scenario& s, const InstancePair& inst, const RobotModel& robot, const std::string& method,
                        const PoseKeypointEstimator* estimator, const TrialDraws& d, const FrameHook& hook,
                        const InjectedFault* fault, const std::string& log_path, int log_every,
                        double frame_period_s, double* physics_s);

}  // namespace kpam2::experiment
