#pragma once
// Frame pacing without drift: after an anchor (start, or any change of speed, pause or position)
// at host time t0 and frame count k0, frame k is due at t0 + (k - k0) / (rate * speed), computed
// from k, never by adding periods, so late wake-ups do not accumulate (PlusLib's scheme).
#include <cmath>
#include <cstdint>

namespace emalive::drivers {

class Pacer {
 public:
  Pacer(double rate_hz, double speed) : rate_hz_(rate_hz), speed_(speed) {}

  // Restarts the schedule: frame k is due at t_ns.
  void anchor(std::int64_t t_ns, std::uint64_t k) {
    t0_ns_ = t_ns;
    k0_ = k;
  }
  void setSpeed(double speed) { speed_ = speed; }
  double speed() const { return speed_; }
  bool unpaced() const { return speed_ <= 0.0; }

  // Due time of frame k (k >= the anchor frame). Meaningless when unpaced().
  std::int64_t dueNs(std::uint64_t k) const {
    double dt_ns = static_cast<double>(k - k0_) * 1e9 / (rate_hz_ * speed_);
    return t0_ns_ + static_cast<std::int64_t>(std::llround(dt_ns));
  }

 private:
  double rate_hz_;
  double speed_;
  std::int64_t t0_ns_ = 0;
  std::uint64_t k0_ = 0;
};

}  // namespace emalive::drivers
