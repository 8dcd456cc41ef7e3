#pragma once
// The Prometheus text exposition format (version 0.0.4), written in one place for every part
// that reports metrics (the hub, the daemon, the latency histograms): "# HELP", "# TYPE", then
// samples "name{labels} value", values as integers or %.17g (round-trips a double).
#include <cstdint>
#include <string>

namespace emalive::server {

class PrometheusText {
 public:
  explicit PrometheusText(std::string& out) : out_(out) {}
  // The HELP and TYPE lines of a metric family (type: counter, gauge, histogram).
  void family(const std::string& name, const std::string& help, const char* type);
  // One sample; labels without braces ("stage=\"solve\""), empty for none.
  void sample(const std::string& name, double value, const std::string& labels = "");
  void sample(const std::string& name, std::uint64_t value, const std::string& labels = "");
  // A family of one unlabelled sample.
  template <typename V>
  void metric(const std::string& name, const std::string& help, const char* type, V value) {
    family(name, help, type);
    sample(name, value);
  }

 private:
  void name(const std::string& name, const std::string& labels);
  std::string& out_;
};

}  // namespace emalive::server
