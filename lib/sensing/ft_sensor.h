// Wrist force/torque sensor model: the simulator's ideal wrench at the sensor frame S plus a bias
// that drifts (a random walk), Gaussian noise, a first-order low-pass filter and a sample delay.
// Parameters are model data; the filter state, the drift and the delay line, and the random
// generator are per-trial data passed in.
#pragma once

#include <vector>

#include "common/random.h"

#include "common/notation.h"

namespace kpam2 {

struct FtSensorParams {
  Vector6 bias_S = Vector6::Zero();  // constant offset [τ (N·m); f (N)], in S
  double force_noise_sigma_N = 0.0;  // white noise σ per force axis (N)
  double torque_noise_sigma_Nm = 0.0;  // white noise σ per torque axis (N·m)
  double cutoff_hz = 0.0;            // first-order low-pass cutoff; 0 disables the filter
  // Bias drift: a random walk per axis, σ after one second (N/√s, N·m/√s); 0: a constant bias.
  double force_drift_N_per_sqrt_s = 0.0;
  double torque_drift_Nm_per_sqrt_s = 0.0;
  double delay_s = 0.0;  // the reading returned is the one from this long ago (whole calls of dt_s)
  // Where the wrench comes from: a wrist force/torque sensor (the simulator's ideal wrench), or
  // estimated from joint torque sensors (sensing/joint_torque_wrench.h) with white noise of this σ
  // on each joint's reading; either then gets the noise, drift, filter and delay above.
  enum class Source { kWristFt, kJointTorques };
  Source source = Source::kWristFt;
  double joint_torque_noise_sigma_Nm = 0.0;
};

struct FtSensorState {
  Vector6 filtered_S = Vector6::Zero();
  bool initialised = false;
  Vector6 drift_S = Vector6::Zero();  // the bias's walk so far
  std::vector<Vector6> delay_line;    // the last readings, oldest first (delay_s > 0)
};

// One sensor reading F_S_S ([τ; f] that the tool exerts on the sensor, at S, in S) from the ideal
// wrench, after a time step dt_s. Draws noise from `rng`.
Vector6 MeasureWrench(const FtSensorParams& params, const Vector6& F_S_S_ideal, double dt_s,
                      Rng& rng, FtSensorState& state);

}  // namespace kpam2
