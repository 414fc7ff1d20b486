#include "experiment/runner.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "agent/insertion_agent.h"
#include "agent/open_loop_agent.h"
#include "common/error.h"
#include "experiment/draws.h"
#include "experiment/peg_hole_task.h"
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

std::vector<TrialRecord> RunScenario(const Scenario& s, const RunOptions& o) {
  fs::create_directories(o.out_dir);
  {
    std::ofstream f(o.out_dir + "/scenario.resolved.json");
    f << ResolvedScenarioJson(s);
  }
  const std::string objects_out = o.out_dir + "/objects";
  fs::create_directories(objects_out);
  std::vector<InstancePair> instances;
  for (const auto& spec : s.instances) instances.push_back(BuildInstance(s, spec, objects_out));
  const RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());

  std::ofstream trials(o.out_dir + "/trials.jsonl", std::ios::trunc);
  std::ofstream timing(o.out_dir + "/timing.jsonl", std::ios::trunc);
  fs::create_directories(o.out_dir + "/renders");
  TrialRenderer renderer(o.out_dir + "/renders");
  std::vector<TrialRecord> records;
  int total = 0, done = 0;
  for (const auto& m : s.methods) total += m.trials;
  const auto run_start = std::chrono::steady_clock::now();
  for (const MethodSpec& method : s.methods) {
    int failures = 0;
    for (int i = 0; i < method.trials; ++i) {
      const TrialDraws d = DrawTrial(s, i);
      const InstancePair& inst = instances[d.instance];
      TrialRecord r;
      r.trial = i;
      r.id = method.name + "/" + std::to_string(i);
      r.task = s.task;
      r.method = method.name;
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
      FrameHook hook;
      if (i < s.renders) hook = renderer.Hook(method.name + "_" + std::to_string(i), setup.X_WH);

      const auto t0 = std::chrono::steady_clock::now();
      double physics_s = 0;
      try {
        std::unique_ptr<Agent> agent = MakeAgent(method.name, s);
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
        physics_s = out.physics_wall_s;
      } catch (const InputError&) {
        throw;
      } catch (const std::exception& e) {
        r.success = false;
        r.failure = Failure::kError;
        r.failure_detail = e.what();
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      trials << ToJsonLine(r) << "\n";
      trials.flush();
      char line[160];
      std::snprintf(line, sizeof line, "{\"id\": \"%s\", \"wall_s\": %.4f, \"physics_wall_s\": %.4f}\n", r.id.c_str(),
                    wall, physics_s);
      timing << line;
      timing.flush();
      failures += !r.success;
      ++done;
      if (o.progress) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        std::fprintf(stderr, "[%d/%d] %-16s %-22s %-8s %-22s  failures %d  elapsed %.0f s\n", done, total, r.id.c_str(),
                     r.instance.c_str(), r.success ? "success" : "failure",
                     r.success ? "" : ToString(r.failure).c_str(), failures, elapsed);
      }
      records.push_back(std::move(r));
    }
  }
  WriteTables(records, o.out_dir);
  return records;
}

}  // namespace kpam2::experiment
