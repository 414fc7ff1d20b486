// Wrist force/torque sensor model: the simulator's ideal wrench at the sensor frame S plus bias,
// Gaussian noise and a first-order low-pass filter. Parameters are model data; the filter state
// and the random generator are per-trial data passed in.
#pragma once

#include "common/random.h"

#include "common/notation.h"

namespace kpam2 {

struct FtSensorParams {
  Vector6 bias_S = Vector6::Zero();  // constant offset [τ (N·m); f (N)], in S
  double force_noise_sigma_N = 0.0;  // white noise σ per force axis (N)
  double torque_noise_sigma_Nm = 0.0;  // white noise σ per torque axis (N·m)
  double cutoff_hz = 0.0;            // first-order low-pass cutoff; 0 disables the filter
};

struct FtSensorState {
  Vector6 filtered_S = Vector6::Zero();
  bool initialised = false;
};

// One sensor reading F_S_S ([τ; f] that the tool exerts on the sensor, at S, in S) from the ideal
// wrench, after a time step dt_s. Draws noise from `rng`.
Vector6 MeasureWrench(const FtSensorParams& params, const Vector6& F_S_S_ideal, double dt_s,
                      Rng& rng, FtSensorState& state);

}  // namespace kpam2
