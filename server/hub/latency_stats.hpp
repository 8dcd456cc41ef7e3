#pragma once
// Latency of one pipeline stage: a Prometheus histogram (cumulative buckets, sum, count) and
// the percentiles of the most recent samples for the status message. record() is thread-safe
// and cheap (a few atomics and a short lock), so any stage can call it per frame.
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace emalive::server {

class LatencyStats {
 public:
  // Upper bounds of the histogram buckets, seconds (+Inf is implicit).
  // From 5 us: the cheapest processing stages (device poses, head correction) take microseconds.
  static constexpr std::array<double, 15> kBucketsS{5e-6, 10e-6, 20e-6, 50e-6, 100e-6, 200e-6, 500e-6, 1e-3,
                                                    2e-3, 5e-3, 10e-3, 20e-3, 50e-3, 100e-3, 1.0};

  void record(double seconds);
  // Percentile q in [0, 1] of the last kRecent samples, seconds; 0 when there are none.
  double recentPercentile(double q) const;
  std::uint64_t count() const { return count_.load(); }
  // Appends `name_bucket{le=…,<labels>}`, `name_sum`, `name_count` lines (no HELP/TYPE).
  void appendPrometheus(std::string& out, const std::string& name, const std::string& labels) const;

 private:
  static constexpr std::size_t kRecent = 2048;
  std::array<std::atomic<std::uint64_t>, kBucketsS.size() + 1> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
  mutable std::mutex recent_mutex_;
  std::vector<double> recent_ = std::vector<double>(kRecent, 0.0);
  std::size_t next_ = 0, filled_ = 0;
};

}  // namespace emalive::server
