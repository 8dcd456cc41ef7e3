#pragma once
// Portable pseudo-random numbers for the simulator: xoshiro256** seeded through splitmix64, and
// Gaussian deviates by the Marsaglia polar method. Unlike <random>'s distributions (whose
// algorithms are implementation-defined), every platform gets the same sequence for a seed, so
// simulated sessions are reproducible bit for bit wherever sqrt and log are IEEE-exact.
#include <cstdint>

namespace emalive::core {

class Prng {
 public:
  explicit Prng(std::uint64_t seed);

  std::uint64_t nextU64();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal deviate (mean 0, standard deviation 1).
  double normal();

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// One splitmix64 step: the seeding function, also handy to derive independent sub-seeds.
std::uint64_t splitmix64(std::uint64_t& state);

}  // namespace emalive::core
