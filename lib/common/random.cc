#include "common/random.h"

#include <cmath>

namespace kpam2 {

double Rng::Uniform01() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

double Rng::Uniform(double lo, double hi) { return lo == hi ? lo : lo + (hi - lo) * Uniform01(); }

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

}  // namespace kpam2
