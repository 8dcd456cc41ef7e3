#include "server/hub/latency_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "server/hub/prometheus_text.hpp"

namespace emalive::server {

void LatencyStats::record(double seconds) {
  if (!(seconds >= 0.0)) seconds = 0.0;
  std::size_t b = 0;
  while (b < kBucketsS.size() && seconds > kBucketsS[b]) ++b;
  buckets_[b].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(static_cast<std::uint64_t>(std::min(seconds, 1e6) * 1e9), std::memory_order_relaxed);
  std::lock_guard<std::mutex> lock(recent_mutex_);
  recent_[next_] = seconds;
  next_ = (next_ + 1) % kRecent;
  filled_ = std::min(filled_ + 1, kRecent);
}

double LatencyStats::recentPercentile(double q) const {
  std::vector<double> v;
  {
    std::lock_guard<std::mutex> lock(recent_mutex_);
    v.assign(recent_.begin(), recent_.begin() + static_cast<std::ptrdiff_t>(filled_));
  }
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * double(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void LatencyStats::appendPrometheus(std::string& out, const std::string& name,
                                    const std::string& labels) const {
  PrometheusText text(out);
  const std::string sep = labels.empty() ? "" : ",";
  std::uint64_t cumulative = 0;
  char le[64];
  for (std::size_t b = 0; b <= kBucketsS.size(); ++b) {
    cumulative += buckets_[b].load(std::memory_order_relaxed);
    if (b < kBucketsS.size())
      std::snprintf(le, sizeof le, "%g", kBucketsS[b]);
    else
      std::snprintf(le, sizeof le, "+Inf");
    text.sample(name + "_bucket", cumulative, labels + sep + "le=\"" + le + "\"");
  }
  text.sample(name + "_sum", double(sum_ns_.load()) * 1e-9, labels);
  text.sample(name + "_count", cumulative, labels);
}

}  // namespace emalive::server
