#include "sensing/ft_sensor.h"

#include <cmath>

namespace kpam2 {

Vector6 MeasureWrench(const FtSensorParams& params, const Vector6& F_S_S_ideal, double dt_s,
                      Rng& rng, FtSensorState& state) {
  Vector6 raw = F_S_S_ideal + params.bias_S;
  if (params.force_noise_sigma_N > 0 || params.torque_noise_sigma_Nm > 0) {
    for (int i = 0; i < 3; ++i) raw[i] += params.torque_noise_sigma_Nm * rng.Normal();
    for (int i = 3; i < 6; ++i) raw[i] += params.force_noise_sigma_N * rng.Normal();
  }
  if (params.force_drift_N_per_sqrt_s > 0 || params.torque_drift_Nm_per_sqrt_s > 0) {
    const double s = std::sqrt(dt_s);
    for (int i = 0; i < 3; ++i) state.drift_S[i] += params.torque_drift_Nm_per_sqrt_s * s * rng.Normal();
    for (int i = 3; i < 6; ++i) state.drift_S[i] += params.force_drift_N_per_sqrt_s * s * rng.Normal();
    raw += state.drift_S;
  }
  Vector6 out = raw;
  if (params.cutoff_hz > 0) {
    if (!state.initialised) {
      state.filtered_S = raw;
      state.initialised = true;
    } else {
      const double rc = 1.0 / (2.0 * M_PI * params.cutoff_hz);
      const double alpha = dt_s / (rc + dt_s);
      state.filtered_S += alpha * (raw - state.filtered_S);
    }
    out = state.filtered_S;
  }
  if (params.delay_s <= 0) return out;
  // A delay line of n readings: until it has filled, the first reading stands for the earlier ones.
  const size_t n = static_cast<size_t>(std::lround(params.delay_s / dt_s));
  if (n == 0) return out;
  if (state.delay_line.empty()) state.delay_line.assign(n, out);
  const Vector6 delayed = state.delay_line.front();
  state.delay_line.erase(state.delay_line.begin());
  state.delay_line.push_back(out);
  return delayed;
}

}  // namespace kpam2
