#include "scenario/scenario_hardware.h"

#include <cmath>

namespace kpam2::experiment::internal {
namespace {

const Bounds kForceNoiseN{0, 100};
const Bounds kTorqueNoiseNm{0, 10};
const Bounds kCutoffHz{0, 10000};
const Bounds kControlPeriodMs{0, 100};
const Bounds kCommandDelayMs{0, 100};

}  // namespace

// The wrist sensor's noise: white Gaussian per axis, then (cutoff_hz > 0) a first-order low-pass
// (sensing/ft_sensor.h); the keys absent keep the ideal sensor's zeros.
void ReadWristSensor(FieldReader& r, const Json& root, FtSensorParams* s) {
  if (!root.contains("wrist_sensor")) return;
  const Json& j = root.at("wrist_sensor");
  if (!r.Object(j, "/wrist_sensor",
                {"force_noise_sigma_N", "torque_noise_sigma_Nm", "cutoff_hz", "force_drift_N_per_sqrt_s",
                 "torque_drift_Nm_per_sqrt_s", "delay_ms"}))
    return;
  r.Number(j, "/wrist_sensor", "force_noise_sigma_N", Unit::kSi, kForceNoiseN, &s->force_noise_sigma_N);
  r.Number(j, "/wrist_sensor", "torque_noise_sigma_Nm", Unit::kSi, kTorqueNoiseNm, &s->torque_noise_sigma_Nm);
  r.Number(j, "/wrist_sensor", "cutoff_hz", Unit::kSi, kCutoffHz, &s->cutoff_hz);
  r.Number(j, "/wrist_sensor", "force_drift_N_per_sqrt_s", Unit::kSi, kForceNoiseN, &s->force_drift_N_per_sqrt_s);
  r.Number(j, "/wrist_sensor", "torque_drift_Nm_per_sqrt_s", Unit::kSi, kTorqueNoiseNm, &s->torque_drift_Nm_per_sqrt_s);
  r.Number(j, "/wrist_sensor", "delay_ms", Unit::kMm, kCommandDelayMs, &s->delay_s);  // ms → s: the mm factor
}

// The control period and command delay; each a whole number of the simulator's time steps.
void ReadActuation(FieldReader& r, const Json& root, double time_step_s, ActuationSpec* a) {
  if (!root.contains("actuation")) return;
  const Json& j = root.at("actuation");
  if (!r.Object(j, "/actuation", {"control_period_ms", "command_delay_ms"})) return;
  const auto steps = [&](const char* key, double value_s) {
    const double n = value_s / time_step_s;
    if (std::abs(n - std::round(n)) > 1e-6)
      r.Error(Child("/actuation", key), "expected a whole number of the simulator's time steps (" +
                                             internal::FormatFixed(time_step_s * 1e3, 4) + " ms), got " +
                                             internal::FormatFixed(value_s * 1e3, 4) + " ms");
  };
  // Milliseconds to seconds is the millimetre unit's factor.
  if (j.contains("control_period_ms") && r.NumberAt(j.at("control_period_ms"), "/actuation/control_period_ms",
                                                    Unit::kMm, kControlPeriodMs, &a->control_period_s)) {
    if (a->control_period_s == 0) {
      r.Error("/actuation/control_period_ms", "expected a period above 0 ms (leave it out for the simulator's time step)");
    } else {
      steps("control_period_ms", a->control_period_s);
    }
  }
  if (j.contains("command_delay_ms") && r.NumberAt(j.at("command_delay_ms"), "/actuation/command_delay_ms", Unit::kMm,
                                                   kCommandDelayMs, &a->command_delay_s))
    steps("command_delay_ms", a->command_delay_s);
}

}  // namespace kpam2::experiment::internal
