// Seeded randomness that gives the same numbers with any standard library: the generator is
// std::mt19937_64 (its output is fully specified by the standard) and the distributions are
// written here, not taken from <random> (the standard library's distributions are
// implementation-defined, so records made with them match only within one library). Every
// random draw of the project goes through an Rng seeded explicitly; none is global.
#pragma once

#include <cstdint>
#include <random>

#include "common/notation.h"

namespace kpam2 {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Uniform01();                        // [0, 1), 53 random bits
  double Uniform(double lo, double hi);      // [lo, hi); lo == hi gives lo without a draw
  double Normal();                           // standard normal (Box–Muller, the spare kept)
  Vector3 UnitVector();                      // uniform on the sphere
  std::uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace kpam2
