// Deterministic, platform-independent random numbers: the same seed gives the
// same sequence with every compiler and standard library (std::mt19937_64
// is specified exactly; the standard distributions are not, so they are not
// used). The one random-number helper of the project.
#pragma once

#include <cstdint>
#include <random>

namespace aerostack {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits, and in [a, b).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  int Int(int n) { return static_cast<int>(Uniform() * n) % n; }  // [0, n)
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Marsaglia's polar method; the spare value is kept).
  double Normal();
  uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace aerostack
