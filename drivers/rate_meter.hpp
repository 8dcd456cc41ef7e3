#pragma once
// The frame rate a device really delivers, from its own sequence numbers and timestamps: over a
// window of at least `window_s` seconds, (seq_last - seq_first) / (t_last - t_first). Counting
// sequence numbers rather than frames received makes frames lost on the way not lower the
// figure: it is the device's rate, not our reception's. A step back in seq or t (a seek, a
// restarted device) restarts the window.
#include <cstdint>

namespace emalive::drivers {

class RateMeter {
 public:
  explicit RateMeter(double window_s = 1.0) : window_s_(window_s) {}

  // One frame. Returns true when a new figure is available (rateHz()).
  bool add(std::uint64_t seq, double t_s) {
    if (!started_ || seq < seq0_ || t_s < t0_) {
      started_ = true;
      seq0_ = seq;
      t0_ = t_s;
      return false;
    }
    const double dt = t_s - t0_;
    if (dt < window_s_) return false;
    rate_hz_ = static_cast<double>(seq - seq0_) / dt;
    seq0_ = seq;
    t0_ = t_s;
    return true;
  }
  void reset() { started_ = false; }
  double rateHz() const { return rate_hz_; }  // 0 until the first window is complete

 private:
  double window_s_;
  bool started_ = false;
  std::uint64_t seq0_ = 0;
  double t0_ = 0;
  double rate_hz_ = 0;
};

}  // namespace emalive::drivers
