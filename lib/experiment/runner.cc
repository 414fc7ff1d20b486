#include "experiment/runner.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "agent/insertion_agent.h"
#include "agent/open_loop_agent.h"
#include "common/error.h"
#include "experiment/draws.h"
#include "experiment/peg_hole_task.h"
#include "experiment/progress.h"
#include "experiment/sweep.h"
#include "experiment/tables.h"
#include "objects/peg_params_json.h"
#include "objects/user_mesh.h"
#include "render/renderer.h"
#include "robot/kinematics.h"
#include "viz/world_scene.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;

struct InstancePair {
  objects::ObjectInstance peg;
  objects::ObjectInstance hole;
  bool tuned_on = false;
};

InstancePair BuildInstance(const Scenario& s, const InstanceSpec& spec, const std::string& objects_out) {
  InstancePair p;
  if (!spec.mesh_path.empty()) {
    p.peg = objects::LoadUserPeg(spec.mesh_path, spec.keypoints_path, spec.mesh_density_kg_m3, objects_out);
  } else {
    objects::PegParams params = spec.params ? *spec.params : objects::LoadCatalogPeg(std::string(KPAM2_SOURCE_DIR) + "/objects", spec.catalog);
    params.name = spec.name;
    p.peg = objects::MakePeg(params, objects_out);
  }
  p.peg.name = spec.name;
  p.hole = objects::MakeHoleFor(p.peg, s.hole, objects_out);
  p.tuned_on = spec.tuned_on;
  return p;
}

double Angle(const Isometry3& E) { return Eigen::AngleAxisd(E.linear()).angle(); }

// Renders the first and last frame of a trial into out_dir/renders.
class TrialRenderer {
 public:
  explicit TrialRenderer(std::string dir) : dir_(std::move(dir)) {}
  FrameHook Hook(const std::string& stem, const Isometry3& X_WH) {
    return [this, stem, X_WH](const sim::World& world, const char* which) {
      if (!context_) context_ = std::make_unique<render::OsmesaContext>(640, 480);
      const viz::WorldScene scene(world);
      const auto intr = render::CameraIntrinsics::FromVerticalFov(640, 480, 40 * M_PI / 180);
      const Vector3 target = X_WH.translation() + Vector3(0, 0, 0.06);
      const Isometry3 X_WC = render::LookAt(target + Vector3(0.35, -0.45, 0.25), target, Vector3::UnitZ());
      const auto out = render::Render(*context_, scene.Calc(world), X_WC, intr, {true, false, false});
      render::WritePng(out.rgb, dir_ + "/" + stem + "_" + which + ".png");
    };
  }

 private:
  std::string dir_;
  std::unique_ptr<render::OsmesaContext> context_;
};

// One trial of `method` on the draws `d`: builds the setup from the draws (truth for the world,
// truth × detection error for perception), runs it and fills the record. Never throws for a
// failure inside the trial: that becomes Failure::kError with the message.
TrialRecord RunOneTrial(const Scenario& s, const InstancePair& inst, const RobotModel& robot, const std::string& method,
                        const TrialDraws& d, const FrameHook& hook, double* physics_s) {
  TrialRecord r;
  r.trial = d.index;
  r.id = method + "/" + std::to_string(d.index);
  r.task = s.task;
  r.method = method;
  r.instance = inst.peg.name;
  r.instance_tuned_on = inst.tuned_on;
  r.seed = d.seed;
  r.grasp_perturbation = d.grasp;
  r.placement = d.placement;
  r.peg_keypoint_error_m = d.peg_error.translation().norm();
  r.peg_keypoint_error_rad = Angle(d.peg_error);
  r.hole_keypoint_error_m = d.hole_error.translation().norm();
  r.hole_keypoint_error_rad = Angle(d.hole_error);

  PegHoleTrialSetup setup;
  setup.peg = &inst.peg;
  setup.hole = &inst.hole;
  const Isometry3 X_OG = inst.peg.X_OG_nominal * GraspPerturbationTransform(d.grasp);
  setup.X_GO = X_OG.inverse();
  const Isometry3 X_GK_true = setup.X_GO * inst.peg.keypoints.at("peg_end");
  setup.X_GK_est = X_GK_true * d.peg_error;
  Isometry3 X_WHo = Isometry3::Identity();  // the hole body frame is its hole_top frame
  X_WHo.linear() = Eigen::AngleAxisd(d.placement[2], Vector3::UnitZ()).toRotationMatrix();
  X_WHo.translation() = Vector3(d.placement[0], d.placement[1], s.hole.depth_m + s.hole.base_m);
  setup.X_WH = X_WHo * inst.hole.keypoints.at("hole_top");
  setup.X_WH_est = setup.X_WH * d.hole_error;
  setup.approach_height_m = s.approach_height_m;
  setup.time_limit_s = s.time_limit_s;
  setup.success_depth_m = s.success_depth_m;
  setup.force_limit_N = s.force_limit_N;
  setup.clearance_m = s.hole.clearance_m;
  setup.sim = s.sim;
  setup.sensor_seed = d.sensor_seed;
  try {
    std::unique_ptr<Agent> agent = MakeAgent(method, s);
    const PegHoleOutcome out = RunPegHoleTrial(robot, setup, *agent, hook);
    r.success = out.success;
    r.failure = out.failure;
    r.failure_detail = out.detail;
    r.final_depth_m = out.final_depth_m;
    r.final_lateral_m = out.final_lateral_m;
    r.peak_force_N = out.peak_force_N;
    r.peak_penetration_m = out.peak_penetration_m;
    r.penetration_flag = out.peak_penetration_m > 0.5 * s.hole.clearance_m;
    r.sim_time_s = out.sim_time_s;
    *physics_s = out.physics_wall_s;
  } catch (const std::exception& e) {
    r.success = false;
    r.failure = Failure::kError;
    r.failure_detail = e.what();
  }
  return r;
}

}  // namespace

std::unique_ptr<Agent> MakeAgent(const std::string& method, const Scenario& scenario) {
  if (method == "closed_loop") {
    InsertionAgentParams p;
    return std::make_unique<InsertionAgent>(p);
  }
  if (method == "open_loop") {
    OpenLoopAgentParams p;
    return std::make_unique<OpenLoopAgent>(p);
  }
  throw InputError(scenario.source, "/methods", "unknown method '" + method + "'");
}

RunResult RunScenario(const Scenario& s, const RunOptions& o) {
  const std::vector<Job> jobs = ShardJobs(ListJobs(s.methods), o.shard);
  fs::create_directories(o.out_dir);
  const DirectoryLock lock(o.out_dir);
  PreviousResults prev = PrepareOutputDir(s, o.shard, jobs, o.out_dir, o.existing);
  const std::string trials_path = o.out_dir + "/trials.jsonl";
  std::vector<const Job*> pending;
  for (const Job& j : jobs)
    if (!prev.trial_lines.count(j.id())) pending.push_back(&j);
  int already_failed = 0;
  for (const auto& [id, line] : prev.trial_lines) already_failed += !FromJsonLine(line, trials_path, 0).success;

  const std::string objects_out = o.out_dir + "/objects";
  fs::create_directories(objects_out);
  std::vector<InstancePair> instances;
  for (const auto& spec : s.instances) instances.push_back(BuildInstance(s, spec, objects_out));
  const RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const std::string render_dir = o.out_dir + "/renders";
  fs::create_directories(render_dir);

  AppendOnlyFile trials(trials_path);
  AppendOnlyFile timing(o.out_dir + "/timing.jsonl");
  SweepProgress progress(static_cast<int>(jobs.size()), static_cast<int>(prev.trial_lines.size()), already_failed,
                         {o.progress, ::isatty(STDERR_FILENO) == 1, 10.0});
  std::mutex mutex;  // guards the files, the line maps, `error` and `running`
  std::condition_variable finished;
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  std::atomic<size_t> next_job{0};
  const auto stopping = [&]() { return failed.load() || (o.stop != nullptr && o.stop->load() > 0); };

  auto worker = [&]() {
    try {
      while (!stopping()) {
        const size_t k = next_job++;
        if (k >= pending.size()) break;
        const Job& job = *pending[k];
        TrialRenderer renderer(render_dir);
        FrameHook hook;
        const TrialDraws d = DrawTrial(s, job.index);
        if (job.index < s.renders) {
          Isometry3 X_WH = Isometry3::Identity();
          X_WH.translation() = Vector3(d.placement[0], d.placement[1], s.hole.depth_m + s.hole.base_m);
          hook = renderer.Hook(job.method + "_" + std::to_string(job.index), X_WH);
        }
        double physics_s = 0;
        const auto t0 = std::chrono::steady_clock::now();
        const TrialRecord record = RunOneTrial(s, instances[d.instance], robot, job.method, d, hook, &physics_s);
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string line = ToJsonLine(record);
        char time_line[240];
        std::snprintf(time_line, sizeof time_line, "{\"id\": \"%s\", \"wall_s\": %.4f, \"physics_wall_s\": %.4f}",
                      record.id.c_str(), wall_s, physics_s);
        std::lock_guard<std::mutex> guard(mutex);
        trials.Append(line + "\n", true);  // whole line, on disk before the trial counts as done
        timing.Append(std::string(time_line) + "\n", false);
        prev.trial_lines[record.id] = line;
        prev.timing_lines[record.id] = time_line;
        progress.TrialDone(record);
      }
    } catch (...) {
      std::lock_guard<std::mutex> guard(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };

  const int threads = std::max(1, std::min<int>(o.threads, static_cast<int>(pending.size())));
  progress.Start(threads);
  int running = threads;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&]() {
      worker();
      std::lock_guard<std::mutex> guard(mutex);
      --running;
      finished.notify_all();
    });
  }
  // This thread keeps the progress line moving until the workers are done.
  {
    std::unique_lock<std::mutex> guard(mutex);
    while (running > 0) {
      finished.wait_for(guard, std::chrono::milliseconds(250));
      guard.unlock();
      progress.Refresh();
      guard.lock();
    }
  }
  for (auto& t : pool) t.join();

  RunResult result;
  result.total = static_cast<int>(jobs.size());
  result.resumed = static_cast<int>(jobs.size() - pending.size());
  const std::vector<std::string> lines = WriteCanonicalResults(o.out_dir, jobs, prev.trial_lines, prev.timing_lines);
  result.interrupted = lines.size() < jobs.size();
  progress.Finish(result.interrupted);
  if (error) std::rethrow_exception(error);
  // The records as written, so that these tables equal those of a resumed or merged run.
  result.records = ParseTrialLines(lines, trials_path);
  if (!result.interrupted) WriteTables(result.records, o.out_dir);
  return result;
}

}  // namespace kpam2::experiment
