#include "server/core/sim/amplitude_synth.hpp"

#include <cmath>
#include <limits>

namespace emalive::core {

AmplitudeSynth::AmplitudeSynth(double noise_digits, std::uint64_t seed, T6Polarity polarity)
    : model_(polarity), noise_digits_(noise_digits), sigma_(noise_digits / kAdcDigitsPerUnit), rng_(seed) {}

Vec6 AmplitudeSynth::amplitudesForPose(const CoilPose& pose) {
  if (!pose.valid()) return Vec6::Constant(std::numeric_limits<double>::quiet_NaN());
  // Unit axes are used exactly as given, so the amplitudes are the model of the very pose the
  // caller records as truth; others are normalised.
  const double n = pose.axis.norm();
  Vec6 a = model_.amplitudes(pose.pos_mm, std::abs(n - 1.0) < 1e-12 ? pose.axis : Vec3(pose.axis / n));
  // With noise 0 the amplitudes are exactly the model of the pose.
  if (sigma_ > 0)
    for (int t = 0; t < kTransmitters; ++t) a[t] += sigma_ * rng_.normal();
  return a;
}

void AmplitudeSynth::amplitudesForPoses(const std::vector<CoilPose>& poses, double* out) {
  for (std::size_t c = 0; c < poses.size(); ++c) {
    const Vec6 a = amplitudesForPose(poses[c]);
    for (int t = 0; t < kTransmitters; ++t) out[6 * c + t] = a[t];
  }
}

void AmplitudeSynth::amplitudesForPoses(const std::vector<CoilPose>& poses, float* out) {
  for (std::size_t c = 0; c < poses.size(); ++c) {
    const Vec6 a = amplitudesForPose(poses[c]);
    for (int t = 0; t < kTransmitters; ++t) out[6 * c + t] = static_cast<float>(a[t]);
  }
}

}  // namespace emalive::core
