#pragma once
// SpeechMotion: articulator parameters moving like connected speech, sample by sample.
//
// A syllable clock runs at a rate drawn per syllable (3-8 Hz). Each syllable is a consonant
// gesture (labial, alveolar or velar closure, or none) followed by a vowel (jaw opening, tongue
// body front/back and high/low, lip rounding for back vowels); now and then a pause. Every
// parameter is driven towards its current target by a critically damped second-order system
// (task-dynamics style, natural frequency ~9 Hz), so trajectories are smooth and overshoot-free.
// Constant memory; deterministic for the Prng's seed.
#include <cstdint>

#include "server/core/sim/prng.hpp"

namespace emalive::core {

// Displacements from the rest posture, head frame (x forward, y left, z up).
struct ArticulatorState {
  double jaw_open_deg = 0;     // mandible rotation about the condylar axis, positive opens
  double tongue_front_mm = 0;  // tongue body advance (+x)
  double tongue_high_mm = 0;   // tongue body raise (+z), on top of the jaw
  double tip_up_mm = 0;        // tongue tip raise relative to the body
  double tip_front_mm = 0;     // tongue tip advance relative to the body
  double lip_round_mm = 0;     // protrusion of both lips
  double lower_lip_up_mm = 0;  // lower lip raise relative to the jaw
  double upper_lip_down_mm = 0;
  double tongue_twist_deg = 0; // slow roll of the tongue coils about the midline
};

class SpeechMotion {
 public:
  explicit SpeechMotion(std::uint64_t seed);
  // Advances by dt seconds and returns the new state.
  const ArticulatorState& step(double dt_s);
  double syllableRateHz() const { return rate_hz_; }

 private:
  static constexpr int kDof = 9;
  void newSyllable();
  void setTargets(bool vowel_phase);
  Prng rng_;
  double phase_ = 0;     // 0..1 within the current syllable
  double rate_hz_ = 5;   // current syllable rate
  bool pause_ = false;
  int consonant_ = 0;    // 0 none, 1 labial, 2 alveolar, 3 velar
  double vowel_[4] = {}; // jaw_open, front, high, round
  double target_[kDof] = {};
  double x_[kDof] = {};
  double v_[kDof] = {};
  double twist_phase_ = 0;
  ArticulatorState state_;
};

}  // namespace emalive::core
