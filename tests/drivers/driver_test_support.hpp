#pragma once
// Helpers of the driver tests: deterministic frames, .amp files, a sink that collects what a
// source delivers and lets a test wait for it (timeouts only guard against hangs), a fake clock.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <vector>

#include "drivers/clock.hpp"
#include "drivers/frame_source.hpp"
#include "protocol/frame.hpp"

namespace emalive::test {

// Frame seq with amplitudes that identify it: value i = seq + i / 100, some negative.
inline protocol::Frame makeFrame(std::uint64_t seq) {
  protocol::Frame f;
  f.seq = seq;
  f.t_device_s = static_cast<double>(seq) / 200.0;
  for (int i = 0; i < protocol::kAg500ValuesPerFrame; ++i)
    f.amp[i] = static_cast<float>((i % 3 == 0 ? -1.0 : 1.0) * (static_cast<double>(seq % 1000) + i / 100.0));
  f.valid_mask = static_cast<std::uint16_t>(0x0FFF & ~(seq % 13 == 0 ? 0x0010 : 0));
  return f;
}

// Writes frames' amplitudes as an AG500 .amp file (72 float32 LE per sample).
inline void writeAg500Amp(const std::filesystem::path& path, const std::vector<protocol::Frame>& frames) {
  std::ofstream out(path, std::ios::binary);
  for (const auto& f : frames)
    for (int i = 0; i < protocol::kAg500ValuesPerFrame; ++i) {
      const float v = f.amp[static_cast<std::size_t>(i)];
      std::uint32_t bits;
      std::memcpy(&bits, &v, 4);
      char b[4] = {static_cast<char>(bits), static_cast<char>(bits >> 8), static_cast<char>(bits >> 16),
                   static_cast<char>(bits >> 24)};
      out.write(b, 4);
    }
}

inline std::vector<char> readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Collects frames and status changes; tests wait on predicates over them.
class CollectingSink : public drivers::FrameSink {
 public:
  void onFrame(const protocol::Frame& f) override {
    std::lock_guard<std::mutex> lock(mutex_);
    frames_.push_back(f);
    if (on_frame_) on_frame_(f);
    cv_.notify_all();
  }
  void onStatus(const drivers::SourceStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    statuses_.push_back(s);
    cv_.notify_all();
  }
  // Waits until pred(frames, statuses) holds or timeout passes (a hang guard, not a check of
  // speed). Returns pred's final value.
  bool waitFor(const std::function<bool(const std::vector<protocol::Frame>&,
                                        const std::vector<drivers::SourceStatus>&)>& pred,
               std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return pred(frames_, statuses_); });
  }
  bool waitForFrames(std::size_t n, std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    return waitFor([n](const auto& f, const auto&) { return f.size() >= n; }, timeout);
  }
  bool waitForState(drivers::SourceState s, std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    return waitFor([s](const auto&, const auto& st) {
      for (const auto& x : st) if (x.state == s) return true;
      return false;
    }, timeout);
  }
  std::vector<protocol::Frame> frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  std::vector<drivers::SourceStatus> statuses() {
    std::lock_guard<std::mutex> lock(mutex_);
    return statuses_;
  }
  // Called under the sink's lock for each frame (source thread).
  void setOnFrame(std::function<void(const protocol::Frame&)> f) {
    std::lock_guard<std::mutex> lock(mutex_);
    on_frame_ = std::move(f);
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<protocol::Frame> frames_;
  std::vector<drivers::SourceStatus> statuses_;
  std::function<void(const protocol::Frame&)> on_frame_;
};

// A clock that never waits: sleepUntil(t) jumps to t plus a deterministic "late wake-up" of up
// to max_late_ns, as an overloaded machine would. Records every deadline asked for.
class FakeClock : public drivers::Clock {
 public:
  explicit FakeClock(std::int64_t start_ns = 1'000'000'000, std::int64_t max_late_ns = 0)
      : now_(start_ns), max_late_ns_(max_late_ns) {}
  std::int64_t nowNs() override {
    std::lock_guard<std::mutex> lock(mutex_);
    return now_;
  }
  bool sleepUntil(std::int64_t t_ns) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t_ns > now_) {
      late_state_ = late_state_ * 6364136223846793005ULL + 1442695040888963407ULL;
      std::int64_t late = max_late_ns_ > 0 ? static_cast<std::int64_t>((late_state_ >> 33) % max_late_ns_) : 0;
      now_ = t_ns + late;
    }
    return true;
  }
  void wake() override {}
  void advance(std::int64_t dt_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    now_ += dt_ns;
  }

 private:
  std::mutex mutex_;
  std::int64_t now_;
  std::int64_t max_late_ns_;
  std::uint64_t late_state_ = 42;
};

}  // namespace emalive::test
