#include "server/hub/prometheus_text.hpp"

#include <cstdio>

namespace emalive::server {

void PrometheusText::family(const std::string& name, const std::string& help, const char* type) {
  out_ += "# HELP " + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

void PrometheusText::name(const std::string& name, const std::string& labels) {
  out_ += name;
  if (!labels.empty()) out_ += "{" + labels + "}";
  out_ += ' ';
}

void PrometheusText::sample(const std::string& name, double value, const std::string& labels) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  this->name(name, labels);
  out_ += buf;
  out_ += '\n';
}

void PrometheusText::sample(const std::string& name, std::uint64_t value, const std::string& labels) {
  this->name(name, labels);
  out_ += std::to_string(value);
  out_ += '\n';
}

}  // namespace emalive::server
