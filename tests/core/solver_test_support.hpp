#pragma once
// Simulated sensor tracks for the solver tests and benchmarks: smooth speech-like motion
// (sums of sinusoids, <= ~300 mm/s) of a 5-DOF sensor about a centre, its axis swinging about a
// base direction, and amplitudes from the AG500 model with optional Gaussian noise in ADC digits.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "server/core/model/ag500_model.hpp"
#include "server/core/solve/solve_result.hpp"

namespace emalive::core::test {

constexpr double kDigit = 1.0 / 2500;  // one ADC digit in normalised amplitude units

struct TrackSample {
  SensorPose truth;
  Vec6 amplitudes;
};

// A track of `samples` samples at rate_hz, deterministic in `seed`. centre_mm: mean position;
// sway_mm: motion amplitude per axis.
inline std::vector<TrackSample> simulateTrack(const Ag500Model& model, unsigned seed, int samples, double rate_hz,
                                              const Vec3& centre_mm, double sway_mm, double noise_digits,
                                              const Vec6& cf = Vec6::Ones()) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const double two_pi = 6.283185307179586;
  double freq[3][2], phase[3][2], ang_freq[2], ang_phase[2];
  for (auto& f : freq)
    for (double& v : f) v = 0.5 + 3.5 * u(rng);
  for (auto& f : phase)
    for (double& v : f) v = two_pi * u(rng);
  for (int k = 0; k < 2; ++k) ang_freq[k] = 0.3 + 1.5 * u(rng), ang_phase[k] = two_pi * u(rng);
  Vec3 base(gauss(rng), gauss(rng), gauss(rng));
  base.normalize();
  const Vec3 helper = std::abs(base.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 b1 = base.cross(helper).normalized(), b2 = base.cross(b1);
  std::vector<TrackSample> out(samples);
  for (int i = 0; i < samples; ++i) {
    const double t = i / rate_hz;
    Vec3 p = centre_mm;
    for (int k = 0; k < 3; ++k)
      for (int h = 0; h < 2; ++h) p[k] += 0.5 * sway_mm * std::sin(two_pi * freq[k][h] * t + phase[k][h]);
    // Axis swings up to ~60 degrees about the base direction.
    const double a1 = 0.6 * std::sin(two_pi * ang_freq[0] * t + ang_phase[0]);
    const double a2 = 0.6 * std::sin(two_pi * ang_freq[1] * t + ang_phase[1]);
    const Vec3 axis = (base + std::tan(a1) * b1 + std::tan(a2) * b2).normalized();
    out[i].truth.p_mm = p;
    out[i].truth.axis = axis;
    out[i].amplitudes = model.amplitudes(p, axis, cf);
    if (noise_digits > 0)
      for (int k = 0; k < 6; ++k) out[i].amplitudes[k] += noise_digits * kDigit * gauss(rng);
  }
  return out;
}

// A uniformly random point in the ball of radius r_mm and a uniformly random axis.
inline SensorPose randomPose(std::mt19937_64& rng, double r_mm) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> gauss(0, 1);
  SensorPose pose;
  do {
    pose.p_mm = Vec3(u(rng), u(rng), u(rng));
  } while (pose.p_mm.squaredNorm() > 1);
  pose.p_mm *= r_mm;
  pose.axis = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  return pose;
}

}  // namespace emalive::core::test
