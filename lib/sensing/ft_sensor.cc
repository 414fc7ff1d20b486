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
  if (params.cutoff_hz <= 0) return raw;
  if (!state.initialised) {
    state.filtered_S = raw;
    state.initialised = true;
    return raw;
  }
  const double rc = 1.0 / (2.0 * M_PI * params.cutoff_hz);
  const double alpha = dt_s / (rc + dt_s);
  state.filtered_S += alpha * (raw - state.filtered_S);
  return state.filtered_S;
}

}  // namespace kpam2
