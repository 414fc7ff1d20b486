// Seeded randomness for trials: one scenario seed, per-trial seeds derived from it, and the draws
// of a trial (instance, grasp perturbation, placement, detection noise) made from its own
// generator, so that every method sees identical draws. Portable: the generator is mt19937_64
// (fully specified by the standard) and the distributions are the project's (common/random.h).
#pragma once

#include <cstdint>

#include "common/notation.h"
#include "common/random.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {

// Derived seed of trial `index` (SplitMix64 of the scenario seed and the index).
std::uint64_t TrialSeed(std::uint64_t scenario_seed, int index);

// The trial's random streams. The draws (instance, grasp, placement, detection noise) come from
// the trial seed itself; every other consumer has a stream of its own, seeded from the trial seed
// and the stream's id (StreamSeed), so that one consumer's draws never shift another's. One
// consumer each: tests/arch/layout_test.sh fails when a stream is read in two places of lib/.
enum class Stream : int {
  kPoseCamera = 1,      // the pose baseline's depth-camera noise (tasks/trial.cc)
  kPickPlacement = 2,   // the pick: where the object is put on the table and how it lies (tasks/common/pick.cc)
  kPickPerception = 3,  // the pick: the wrist camera's noise and the detector's draws (tasks/common/pick.cc)
  kPadWidth = 4,        // wiping: the pad's width as the keypoint methods detect it (tasks/wiping/)
  kWristSensor = 5,     // the wrist force/torque sensor's noise (DrawTrial → TrialDraws::sensor_seed)
  kInHandLook = 6,      // the keypoint methods' look at the object in the hand (start.in_hand_look, tasks/trial.cc)
};
// The seed of stream `s` of the trial whose seed is `trial_seed`.
std::uint64_t StreamSeed(std::uint64_t trial_seed, Stream s);

// A uniform draw in the range r (lo == hi: r.lo without a draw).
inline double DrawUniform(Rng& rng, const Range& r) { return rng.Uniform(r.lo, r.hi); }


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
