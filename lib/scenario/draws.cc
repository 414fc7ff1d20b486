#include "scenario/draws.h"

#include <cmath>

namespace kpam2::experiment {

std::uint64_t TrialSeed(std::uint64_t scenario_seed, int index) {
  std::uint64_t z = scenario_seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(index) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::Uniform01() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

double Rng::Uniform(const Range& r) { return r.lo == r.hi ? r.lo : r.lo + (r.hi - r.lo) * Uniform01(); }

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = Uniform01();
  while (u1 <= 0) u1 = Uniform01();
  const double u2 = Uniform01();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2 * M_PI * u2);
  has_spare_ = true;
  return r * std::cos(2 * M_PI * u2);
}

Vector3 Rng::UnitVector() {
  const double z = 2 * Uniform01() - 1;
  const double phi = 2 * M_PI * Uniform01();
  const double s = std::sqrt(std::max(0.0, 1 - z * z));
  return Vector3(s * std::cos(phi), s * std::sin(phi), z);
}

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
  d.grasp << rng.Uniform(s.grasp.along_m), rng.Uniform(s.grasp.across_m), rng.Uniform(s.grasp.roll_rad),
      rng.Uniform(s.grasp.pitch_rad), rng.Uniform(s.grasp.yaw_rad), 0.0;
  if (!s.placement.list.empty()) {
    const PlacementPose& p = s.placement.list[index % s.placement.list.size()];
    d.placement = Eigen::Vector3d(p.x_m, p.y_m, p.yaw_rad);
  } else {
    d.placement = Eigen::Vector3d(rng.Uniform(s.placement.x_m), rng.Uniform(s.placement.y_m),
                                  rng.Uniform(s.placement.yaw_rad));
  }
  d.peg_error = DrawDetectionError(s.perception.grasped, rng);
  d.hole_error = DrawDetectionError(s.perception.fixture, rng);
  d.sensor_seed = rng.Next();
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
