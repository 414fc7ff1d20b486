#include "scenario/draws.h"

#include <cmath>

namespace kpam2::experiment {

std::uint64_t TrialSeed(std::uint64_t scenario_seed, int index) {
  std::uint64_t z = scenario_seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(index) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t StreamSeed(std::uint64_t trial_seed, Stream s) { return TrialSeed(trial_seed, static_cast<int>(s)); }

Isometry3 DrawDetectionError(const DetectionNoise& noise, Rng& rng) {
  // Always draw the same number of variates, so that changing a σ does not shift later draws.
  const Vector3 dp(rng.Normal(), rng.Normal(), rng.Normal());
  const Vector3 axis = rng.UnitVector();
  const double angle = rng.Normal();
  Isometry3 E = Isometry3::Identity();
  E.linear() = Eigen::AngleAxisd(noise.orientation_sigma_rad * angle, axis).toRotationMatrix();
  E.translation() = noise.position_sigma_m * dp;
  return E;
}

TrialDraws DrawTrial(const Scenario& s, int index) {
  TrialDraws d;
  d.index = index;
  d.seed = TrialSeed(s.seed, index);
  Rng rng(d.seed);
  d.instance = s.instances.empty() ? 0 : index % static_cast<int>(s.instances.size());
  d.grasp << DrawUniform(rng, s.grasp.along_m), DrawUniform(rng, s.grasp.across_m), DrawUniform(rng, s.grasp.roll_rad),
      DrawUniform(rng, s.grasp.pitch_rad), DrawUniform(rng, s.grasp.yaw_rad), 0.0;
  if (!s.placement.list.empty()) {
    const PlacementPose& p = s.placement.list[index % s.placement.list.size()];
    d.placement = Eigen::Vector3d(p.x_m, p.y_m, p.yaw_rad);
  } else {
    d.placement = Eigen::Vector3d(DrawUniform(rng, s.placement.x_m), DrawUniform(rng, s.placement.y_m),
                                  DrawUniform(rng, s.placement.yaw_rad));
  }
  d.peg_error = DrawDetectionError(s.perception.grasped, rng);
  d.hole_error = DrawDetectionError(s.perception.fixture, rng);
  d.sensor_seed = StreamSeed(d.seed, Stream::kWristSensor);
  return d;
}

Isometry3 GraspPerturbationTransform(const Vector6& g) {
  Isometry3 D = Isometry3::Identity();
  D.translation() = Vector3(0, g[1], g[0]);
  D.linear() = (Eigen::AngleAxisd(g[4], Vector3::UnitZ()) * Eigen::AngleAxisd(g[3], Vector3::UnitY()) *
                Eigen::AngleAxisd(g[2], Vector3::UnitX()))
                   .toRotationMatrix();
  return D;
}

}  // namespace kpam2::experiment
