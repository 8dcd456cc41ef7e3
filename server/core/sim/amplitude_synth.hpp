#pragma once
// AmplitudeSynth: the AG500 amplitudes of given coil poses, with Gaussian ADC noise.
// Noise is in ADC digits (1 digit = 1/2500 normalised units, spec ag500.md §4), independent per
// channel and transmitter, drawn from the portable Prng so that (seed, poses, noise) gives the
// same amplitudes everywhere. A missing pose (NaN) gives NaN amplitudes.
#include <cstdint>
#include <vector>

#include "server/core/model/ag500_model.hpp"
#include "server/core/sim/coil_pose.hpp"
#include "server/core/sim/prng.hpp"

namespace emalive::core {

constexpr double kAdcDigitsPerUnit = 2500.0;

class AmplitudeSynth {
 public:
  AmplitudeSynth(double noise_digits, std::uint64_t seed, T6Polarity polarity = T6Polarity::New);

  // Noise-free model amplitudes plus noise; out has 6 values per pose (the .amp channel-major
  // order: out[6 c + t]).
  void amplitudesForPoses(const std::vector<CoilPose>& poses, double* out);
  void amplitudesForPoses(const std::vector<CoilPose>& poses, float* out);
  Vec6 amplitudesForPose(const CoilPose& pose);

  double noiseDigits() const { return noise_digits_; }
  const Ag500Model& model() const { return model_; }

 private:
  Ag500Model model_;
  double noise_digits_;
  double sigma_;
  Prng rng_;
};

}  // namespace emalive::core
