#pragma once
// The monotonic clock the paced sources (replay, synth) sleep on. Injectable so that tests can
// check the pacing schedule (an hour of frames, late wake-ups) without waiting for wall time.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

namespace emalive::drivers {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic nanoseconds (any epoch).
  virtual std::int64_t nowNs() = 0;
  // Blocks until nowNs() >= t_ns or wake() is called; true if the time was reached.
  virtual bool sleepUntil(std::int64_t t_ns) = 0;
  // Ends the current (or the next) sleepUntil early; any thread.
  virtual void wake() = 0;
};

// std::chrono::steady_clock, sleeping on a condition variable.
class SteadyClock : public Clock {
 public:
  std::int64_t nowNs() override;
  bool sleepUntil(std::int64_t t_ns) override;
  void wake() override;

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool woken_ = false;
};

// Host steady-clock nanoseconds (the time base of Frame::t_received_ns).
std::int64_t steadyNowNs();

}  // namespace emalive::drivers
