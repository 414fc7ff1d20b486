// How one job of a run is run: its draws, its render hook and log, the generic trial
// (tasks/trial.h), with what a run builds once (the instances, the robot, the methods'
// perception). Shared by the runner (runner.h) and the replay of one recorded trial (replay.h),
// so that a replayed trial is run exactly as the run ran it.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "results/trial_record.h"
#include "robot/robot_model.h"
#include "run/sweep.h"
#include "scenario/scenario.h"
#include "tasks/trial.h"

namespace kpam2::experiment {

// What a trial renders: nothing; keyframes (start, first contact, end as PNGs); or those plus an
// MP4 video. Rendering never changes a result.
enum class RenderMode { kNone, kKeyframes, kVideo };

// What every trial of a scenario is run with, built once per run.
struct TrialResources {
  std::vector<InstanceObjects> instances;  // by the scenario's instance index (TrialDraws::instance)
  RobotModel robot;                        // the default arm (DefaultRobotUrdfPath)
  // The perception of the grasped keypoint of the methods that have one (MakeGraspedEstimator),
  // by method name.
  std::map<std::string, std::shared_ptr<const PoseKeypointEstimator>> estimators;
};

// Builds the scenario's instances and its methods' estimators, their files in objects_out (which
// must exist), and loads the robot.
TrialResources BuildTrialResources(const Scenario& scenario, const std::string& objects_out);

// What one job writes besides its record.
struct JobArtifacts {
  RenderMode render = RenderMode::kNone;  // into render_dir as <stem>_first/_contact/_last.png (+ <stem>.mp4)
  std::string render_dir;
  double video_fps = 25;                  // frames per simulated second, RenderMode::kVideo
  std::string log_path;                   // the per-step time series (TrialLog) as CSV; empty: none
  int log_every = 10;                     // a log row every this many control steps
};

// "<method>_<index>": the stem of a job's render and log files.
std::string JobFileStem(const Job& job);

struct JobRun {
  TrialRecord record;
  double wall_s = 0;     // wall-clock time of the trial
  double physics_s = 0;  // of it, stepping the physics
};

// Runs `job` of `scenario` on its draws (DrawTrial) with `resources`, writing `artifacts`.
// `fault`: test-only injected fault (runner.h), or null. A failure inside the trial is its record's
// (RunOneTrial); render files may still be pending (render::FlushPendingWrites).
JobRun RunJobTrial(const Scenario& scenario, const TrialResources& resources, const Job& job,
                   const JobArtifacts& artifacts, const InjectedFault* fault);

}  // namespace kpam2::experiment
