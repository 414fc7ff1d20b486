// The 6-DOF-pose baseline's registration: one point-to-plane ICP of a 5,000-point partial, noisy
// view of a peg against its 10,000-point template, single-threaded, from a start a few mm and
// degrees off (as the keypoint alignment gives). Reported: time per registration, and over the
// 16 prepared views the mean and worst error of the peg's keypoints located through the estimate
// (err_mm, the peg end and the handle's far end, 100 mm apart) and of its rotation (err_deg),
// mean iterations, fitness and RMSE.
#include <benchmark/benchmark.h>

#include <random>

#include "perception/registration.h"
#include "perception/registration_fixtures.h"

namespace kpam2 {
namespace {

using namespace fixtures;

constexpr double kDeg = M_PI / 180;

struct Problem {
  std::vector<Vector3> p_S;
  Isometry3 X_TS;       // truth
  Isometry3 X_TS_init;  // start
};

std::vector<Problem> MakeProblems(int count) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Problem> problems;
  for (int k = 0; k < count; ++k) {
    Problem pr;
    pr.X_TS = RandomOffset(0.05, 1.0, rng);
    const Vector3 view = Vector3(g(rng), g(rng), g(rng)).normalized();
    const Cloud surface = SampleUnionSurface(PegWithHandle(), 30000, 100 + k);
    const std::vector<Vector3> seen = Corrupt(FacingPoints(surface, view, 4900), 0.5e-3, 0.02, 0.02, rng);
    pr.p_S = Transformed(pr.X_TS.inverse(), seen);
    pr.X_TS_init = pr.X_TS * RandomOffset(0.004, 4 * kDeg, rng);
    problems.push_back(std::move(pr));
  }
  return problems;
}

const IcpTarget& Template() {
  static const IcpTarget target(PegTemplate());
  return target;
}

void BM_IcpRegister(benchmark::State& state) {
  const std::vector<Problem> problems = MakeProblems(16);
  const IcpTarget& target = Template();
  const IcpParams params;
  size_t k = 0;
  for (auto _ : state) {
    const Problem& pr = problems[k++ % problems.size()];
    IcpResult r = target.Register(pr.p_S, pr.X_TS_init, params);
    benchmark::DoNotOptimize(r);
  }
  double sum_t = 0, max_t = 0, sum_r = 0, max_r = 0, iterations = 0, fitness = 0, rmse = 0, converged = 0;
  size_t points = 0;
  for (const Problem& pr : problems) {
    const IcpResult r = target.Register(pr.p_S, pr.X_TS_init, params);
    double et = 0;  // the worse of the two keypoints located through the estimate
    for (const Vector3& p_T : PegKeypoints()) et = std::max(et, PointError(r.X_TS, pr.X_TS, p_T));
    const double er = RotationError(r.X_TS, pr.X_TS);
    sum_t += et, sum_r += er, max_t = std::max(max_t, et), max_r = std::max(max_r, er);
    iterations += r.iterations, fitness += r.fitness, rmse += r.rmse_m, converged += r.converged;
    points += pr.p_S.size();
  }
  const double n = static_cast<double>(problems.size());
  state.counters["source_pts"] = points / n;
  state.counters["template_pts"] = target.cloud().points.size();
  state.counters["err_mm_mean"] = sum_t / n * 1e3;
  state.counters["err_mm_max"] = max_t * 1e3;
  state.counters["err_deg_mean"] = sum_r / n / kDeg;
  state.counters["err_deg_max"] = max_r / kDeg;
  state.counters["iterations"] = iterations / n;
  state.counters["fitness"] = fitness / n;
  state.counters["rmse_mm"] = rmse / n * 1e3;
  state.counters["converged"] = converged / n;
}
BENCHMARK(BM_IcpRegister)->Unit(benchmark::kMillisecond);

// Building the template's k-d tree (once per trial).
void BM_IcpTargetBuild(benchmark::State& state) {
  const Cloud cloud = PegTemplate();
  for (auto _ : state) {
    IcpTarget target(cloud);
    benchmark::DoNotOptimize(target);
  }
}
BENCHMARK(BM_IcpTargetBuild)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kpam2

BENCHMARK_MAIN();
