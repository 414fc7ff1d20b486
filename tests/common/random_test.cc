// The project's own sampling (common/random.h): its numbers follow from the standard-specified
// mt19937_64 output alone (so any standard library gives the same), and they have the right
// distributions.
#include "common/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace kpam2 {
namespace {

TEST(Rng, UniformAndNormalFollowFromTheEngineOutputAlone) {
  std::mt19937_64 engine(42);  // its output sequence is fixed by the C++ standard
  Rng rng(42);
  const auto u01 = [&] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  for (int i = 0; i < 5; ++i) EXPECT_EQ(rng.Uniform01(), u01());
  // Box–Muller on the next two: cos first, the sin kept for the next call.
  const double u1 = u01(), u2 = u01();
  const double r = std::sqrt(-2.0 * std::log(u1));
  EXPECT_EQ(rng.Normal(), r * std::cos(2 * M_PI * u2));
  EXPECT_EQ(rng.Normal(), r * std::sin(2 * M_PI * u2));
  EXPECT_EQ(rng.Next(), engine());
  EXPECT_EQ(rng.Uniform(0.25, 0.25), 0.25);  // a constant range draws nothing …
  EXPECT_EQ(rng.Next(), engine());            // … so the streams stay in step
}

TEST(Rng, DrawsHaveTheirDistributions) {
  Rng rng(7);
  constexpr int kN = 200000;
  double sum = 0, sum2 = 0, usum = 0, umin = 1, umax = 0;
  Vector3 vsum = Vector3::Zero();
  for (int i = 0; i < kN; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum2 += x * x;
    const double u = rng.Uniform(-1.0, 3.0);
    usum += u;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    const Vector3 v = rng.UnitVector();
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    vsum += v;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.01);          // standard normal: mean 0 (σ/√N ≈ 0.002) …
  EXPECT_NEAR(sum2 / kN, 1.0, 0.02);         // … variance 1
  EXPECT_NEAR(usum / kN, 1.0, 0.02);         // uniform on [-1, 3): mean 1
  EXPECT_GE(umin, -1.0);
  EXPECT_LT(umax, 3.0);
  EXPECT_LT((vsum / kN).norm(), 0.01);       // uniform on the sphere: no preferred direction
}

}  // namespace
}  // namespace kpam2
