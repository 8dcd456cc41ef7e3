#include "drivers/clock.hpp"

#include <chrono>

namespace emalive::drivers {

std::int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t SteadyClock::nowNs() { return steadyNowNs(); }

bool SteadyClock::sleepUntil(std::int64_t t_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto deadline = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(t_ns));
  cv_.wait_until(lock, deadline, [&] { return woken_ || std::chrono::steady_clock::now() >= deadline; });
  bool reached = !woken_;
  woken_ = false;
  return reached;
}

void SteadyClock::wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    woken_ = true;
  }
  cv_.notify_all();
}

}  // namespace emalive::drivers
