#include "sensing/ft_sensor.h"

#include <cmath>

#include <gtest/gtest.h>

namespace kpam2 {
namespace {

TEST(FtSensor, BiasNoiseAndFilterBehaveAsConfigured) {
  FtSensorParams p;
  p.bias_S << 0, 0, 0, 0.5, 0, 0;
  p.force_noise_sigma_N = 0.2;
  p.cutoff_hz = 0;
  kpam2::Rng rng(3);
  FtSensorState state;
  const Vector6 truth = Spatial(Vector3::Zero(), Vector3(0, 0, -4.905));
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double fz = MeasureWrench(p, truth, 1e-3, rng, state)[5];
    sum += fz;
    sum2 += fz * fz;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, -4.905, 0.01);
  EXPECT_NEAR(sd, 0.2, 0.01);
  // Bias appears on fx exactly, and a filtered step reaches 63 % after one time constant.
  FtSensorParams f;
  f.cutoff_hz = 10;
  FtSensorState fs;
  MeasureWrench(f, Vector6::Zero(), 1e-3, rng, fs);
  const Vector6 step = Spatial(Vector3::Zero(), Vector3(1, 0, 0));
  Vector6 out;
  const int tau_steps = static_cast<int>(1.0 / (2 * M_PI * 10) / 1e-3);
  for (int i = 0; i < tau_steps; ++i) out = MeasureWrench(f, step, 1e-3, rng, fs);
  // First-order discrete filter: 1 − (1 − α)^n, α = dt / (RC + dt); ≈ 1 − 1/e after one RC.
  const double rc = 1.0 / (2 * M_PI * 10), alpha = 1e-3 / (rc + 1e-3);
  EXPECT_NEAR(out[3], 1 - std::pow(1 - alpha, tau_steps), 1e-12);
  EXPECT_NEAR(out[3], 1 - std::exp(-1.0), 0.05);
  kpam2::Rng r2(3);
  FtSensorState s2;
  FtSensorParams b;
  b.bias_S = p.bias_S;
  EXPECT_DOUBLE_EQ(MeasureWrench(b, truth, 1e-3, r2, s2)[3], 0.5);
}

TEST(FtSensor, SameSeedSameReadings) {
  FtSensorParams p;
  p.force_noise_sigma_N = 0.5;
  p.torque_noise_sigma_Nm = 0.05;
  kpam2::Rng a(42), b(42);
  FtSensorState sa, sb;
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(MeasureWrench(p, Vector6::Zero(), 1e-3, a, sa), MeasureWrench(p, Vector6::Zero(), 1e-3, b, sb));
}

TEST(FtSensor, TheBiasWalksAndTheDelayLineReturnsOldReadings) {
  // Drift: after T seconds the walk's spread is σ·√T (2000 walks of 1 s at 1 kHz).
  FtSensorParams d;
  d.force_drift_N_per_sqrt_s = 0.05;
  kpam2::Rng rng(9);
  double sum2 = 0;
  const int walks = 2000;
  for (int w = 0; w < walks; ++w) {
    FtSensorState st;
    double fz = 0;
    for (int i = 0; i < 1000; ++i) fz = MeasureWrench(d, Vector6::Zero(), 1e-3, rng, st)[5];
    sum2 += fz * fz;
  }
  EXPECT_NEAR(std::sqrt(sum2 / walks), 0.05, 0.0025);
  // Delay: a step appears 3 calls later; until the line has filled, the first reading stands.
  FtSensorParams l;
  l.delay_s = 0.003;
  FtSensorState ls;
  const Vector6 one = Vector6::Constant(1);
  EXPECT_EQ(MeasureWrench(l, Vector6::Zero(), 1e-3, rng, ls), Vector6::Zero());
  for (int i = 1; i <= 5; ++i) {
    const Vector6 out = MeasureWrench(l, one, 1e-3, rng, ls);
    EXPECT_EQ(out, i <= 3 ? Vector6::Zero() : one) << "call " << i;  // call i returns call i − 3's
  }
}

}  // namespace
}  // namespace kpam2
