// Seeded randomness for trials: one scenario seed, per-trial seeds derived from it, and the draws
// of a trial (instance, grasp perturbation, placement, detection noise) made from its own
// generator, so that every method sees identical draws. Portable: the generator is mt19937_64
// (fully specified by the standard) and the distributions are written here, not the library's.
#pragma once

#include <cstdint>
#include <random>

#include "common/notation.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {

// Derived seed of trial `index` (SplitMix64 of the scenario seed and the index).
std::uint64_t TrialSeed(std::uint64_t scenario_seed, int index);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Uniform01();                       // [0, 1)
  double Uniform(const Range& r);           // [lo, hi]; lo == hi gives lo without a draw
  double Normal();                          // standard normal (Box–Muller)
  Vector3 UnitVector();                     // uniform on the sphere
  std::uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

// A detection error: E = [R(angle about a uniform axis) | δp], δp ~ N(0, σ_p² I), angle ~ N(0, σ_r²).
Isometry3 DrawDetectionError(const DetectionNoise& noise, Rng& rng);

struct TrialDraws {
  int index = 0;
  std::uint64_t seed = 0;
  int instance = 0;
  Vector6 grasp = Vector6::Zero();          // [along, across, roll, pitch, yaw]
  Eigen::Vector3d placement = Eigen::Vector3d::Zero();  // [x, y, yaw]
  Isometry3 peg_error = Isometry3::Identity();   // applied to the true X_GK, in K
  Isometry3 hole_error = Isometry3::Identity();  // applied to the true X_WH, in H
  std::uint64_t sensor_seed = 0;
};

TrialDraws DrawTrial(const Scenario& scenario, int index);

// The grasp perturbation Δ = Trans(0, across, along) · Rz(yaw) · Ry(pitch) · Rx(roll), in G.
Isometry3 GraspPerturbationTransform(const Vector6& grasp);

}  // namespace kpam2::experiment
