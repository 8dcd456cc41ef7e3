#include "server/core/sim/speech_motion.hpp"
#include "protocol/math_constants.hpp"

#include <algorithm>
#include <iterator>
#include <cmath>

namespace emalive::core {

namespace {
constexpr double kOmega = 55.0;  // rad/s: ~9 Hz natural frequency, 18 ms time constant
enum Dof { kJaw, kFront, kHigh, kTipUp, kTipFront, kRound, kLowerLip, kUpperLip, kTwist };
}  // namespace

SpeechMotion::SpeechMotion(std::uint64_t seed) : rng_(seed) {
  twist_phase_ = rng_.uniform(0, kTwoPi);
  newSyllable();
  setTargets(false);
}

void SpeechMotion::newSyllable() {
  rate_hz_ = rng_.uniform(3.0, 8.0);
  pause_ = rng_.uniform() < 0.08;
  if (pause_) rate_hz_ = rng_.uniform(1.5, 3.0);  // a pause lasts 0.33-0.67 s
  consonant_ = static_cast<int>(rng_.uniform() * 4.0);
  // Vowel: open vowels lower the jaw and the tongue; back vowels round the lips.
  const double open = rng_.uniform();
  vowel_[0] = 2.0 + 8.0 * open;                               // jaw opening, deg
  vowel_[1] = rng_.uniform(-7.0, 6.0);                         // front/back, mm
  vowel_[2] = 5.0 - 9.0 * open + rng_.uniform(-1.5, 1.5);     // high/low, mm
  vowel_[3] = vowel_[1] < -2.0 ? rng_.uniform(2.0, 5.0) : 0;   // rounding, mm
}

void SpeechMotion::setTargets(bool vowel_phase) {
  std::fill(std::begin(target_), std::begin(target_) + kTwist, 0.0);
  if (pause_) return;  // rest posture
  if (vowel_phase) {
    target_[kJaw] = vowel_[0];
    target_[kFront] = vowel_[1];
    target_[kHigh] = vowel_[2];
    target_[kRound] = vowel_[3];
    return;
  }
  target_[kJaw] = 1.0;
  target_[kFront] = 0.4 * vowel_[1];  // coarticulation with the coming vowel
  target_[kHigh] = 0.3 * vowel_[2];
  switch (consonant_) {
    case 1:  // labial closure: lower lip up to the upper lip
      target_[kLowerLip] = 7.0;
      target_[kUpperLip] = 2.0;
      break;
    case 2:  // alveolar: tip up and forward to the ridge
      target_[kTipUp] = 10.0;
      target_[kTipFront] = 3.0;
      break;
    case 3:  // velar: dorsum up and back
      target_[kHigh] = 9.0;
      target_[kFront] = -6.0;
      break;
    default:
      break;
  }
}

const ArticulatorState& SpeechMotion::step(double dt_s) {
  const bool was_vowel = phase_ >= 0.4;
  phase_ += dt_s * rate_hz_;
  if (phase_ >= 1.0) {
    phase_ -= 1.0;
    newSyllable();
    setTargets(false);
  } else if (!was_vowel && phase_ >= 0.4) {
    setTargets(true);
  }
  twist_phase_ += dt_s * kTwoPi * 0.37;
  if (twist_phase_ > kTwoPi) twist_phase_ -= kTwoPi;
  target_[kTwist] = 6.0 * std::sin(twist_phase_);
  // Semi-implicit Euler in sub-steps of at most 1 ms keeps the oscillator accurate and stable.
  const int sub = std::max(1, static_cast<int>(std::ceil(dt_s / 0.001)));
  const double h = dt_s / sub;
  for (int s = 0; s < sub; ++s)
    for (int i = 0; i < kDof; ++i) {
      v_[i] += h * (kOmega * kOmega * (target_[i] - x_[i]) - 2.0 * kOmega * v_[i]);
      x_[i] += h * v_[i];
    }
  state_.jaw_open_deg = x_[kJaw];
  state_.tongue_front_mm = x_[kFront];
  state_.tongue_high_mm = x_[kHigh];
  state_.tip_up_mm = x_[kTipUp];
  state_.tip_front_mm = x_[kTipFront];
  state_.lip_round_mm = x_[kRound];
  state_.lower_lip_up_mm = x_[kLowerLip];
  state_.upper_lip_down_mm = x_[kUpperLip];
  state_.tongue_twist_deg = x_[kTwist];
  return state_;
}

}  // namespace emalive::core
