// Trial-level benchmarks: one closed-loop and one open-loop peg-hole trial (20 mm square peg,
// 0.2 mm clearance, the hole perceived 1 mm off), trials per minute, and the harness overhead per
// step: time outside World::Step (perception, agent, controller, bookkeeping) over time inside it.
#include <filesystem>

#include <benchmark/benchmark.h>

#include "agent/insertion_agent.h"
#include "agent/open_loop_agent.h"
#include "tasks/insertion/insertion_task.h"
#include "objects/peg_hole.h"

namespace kpam2::experiment {
namespace {

struct Objects {
  objects::ObjectInstance peg, hole;
  Objects() {
    const std::string dir = (std::filesystem::temp_directory_path() / "kpam2_trial_bench").string();
    objects::PegParams p;
    p.name = "square_20";
    peg = objects::MakePeg(p, dir);
    hole = objects::MakeHoleFor(peg, objects::HoleParams{}, dir);
  }
};

PegHoleTrialSetup Setup(const Objects& o) {
  PegHoleTrialSetup s;
  s.peg = &o.peg;
  s.hole = &o.hole;
  s.X_GO = o.peg.X_OG_nominal.inverse();
  s.X_GK_est = s.X_GO * o.peg.keypoints.at("peg_end");
  s.X_WH.translation() = Vector3(0.55, 0.05, 0.04);
  Isometry3 E = Isometry3::Identity();
  E.translation() = Vector3(0.0008, -0.0006, 0);
  s.X_WH_est = s.X_WH * E;
  return s;
}

template <typename AgentT>
void BM_Trial(benchmark::State& state) {
  const Objects o;
  const RobotModel robot = RobotModel::LoadUrdf(DefaultRobotUrdfPath());
  const PegHoleTrialSetup s = Setup(o);
  double physics = 0, total = 0, sim = 0;
  long steps = 0;
  for (auto _ : state) {
    AgentT agent;
    const PegHoleOutcome out = RunPegHoleTrial(robot, s, agent);
    physics += out.physics_wall_s;
    total += out.trial_wall_s;
    steps += out.steps;
    sim += out.sim_time_s;
  }
  state.counters["trials_per_min"] = 60.0 * state.iterations() / total;
  state.counters["us_per_step"] = 1e6 * total / steps;
  state.counters["physics_us_per_step"] = 1e6 * physics / steps;
  state.counters["harness_overhead_pct"] = 100.0 * (total - physics) / physics;
  state.counters["sim_s_per_trial"] = sim / state.iterations();
}
BENCHMARK_TEMPLATE(BM_Trial, InsertionAgent)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_Trial, OpenLoopAgent)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace kpam2::experiment

BENCHMARK_MAIN();
