#include "run/job.h"

#include <chrono>

#include "scenario/draws.h"
#include "tasks/registry.h"

namespace kpam2::experiment {

TrialResources BuildTrialResources(const Scenario& s, const std::string& objects_out) {
  std::vector<InstanceObjects> instances;
  for (const auto& spec : s.instances) instances.push_back(BuildInstanceObjects(s, spec, objects_out));
  TrialResources resources{std::move(instances), RobotModel::LoadUrdf(DefaultRobotUrdfPath()), {}};
  for (const MethodSpec& m : s.methods) {
    if (auto e = MakeGraspedEstimator(m.name, s, objects_out)) resources.estimators[m.name] = std::move(e);
  }
  return resources;
}

std::string JobFileStem(const Job& job) { return job.method + "_" + std::to_string(job.index); }

JobRun RunJobTrial(const Scenario& s, const TrialResources& resources, const Job& job, const JobArtifacts& a,
                   const InjectedFault* fault) {
  const TrialDraws d = DrawTrial(s, job.index);
  FrameHook hook;
  if (a.render != RenderMode::kNone) {
    const Task& task = FindTask(s.task);
    hook = TrialRenderHook(a.render_dir, a.video_fps, JobFileStem(job), task.ViewFrame(s, d), task.View());
  }
  const auto estimator = resources.estimators.find(job.method);
  const double frame_period_s = a.render == RenderMode::kVideo && a.video_fps > 0 ? 1.0 / a.video_fps : 0.0;
  JobRun run;
  const auto t0 = std::chrono::steady_clock::now();
  run.record = RunOneTrial(s, resources.instances[d.instance], resources.robot, job.method,
                           estimator == resources.estimators.end() ? nullptr : estimator->second.get(), d, hook, fault,
                           a.log_path, a.log_every, frame_period_s, &run.physics_s);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

}  // namespace kpam2::experiment
