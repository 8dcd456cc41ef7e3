#pragma once
// Helpers for the format tests: whole-file bytes, synthetic records, FormatError expectations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/pos_record.hpp"

namespace emalive::test {

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string floatBytes(const std::vector<float>& v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), v.data(), s.size());
  return s;
}

// Deterministic plausible poses: positions within +-80 mm, angles within range, rms > 0.
inline protocol::PosRecord syntheticRecord(int sample, int channel) {
  double t = sample * 0.037 + channel * 0.61;
  protocol::PosRecord r;
  r.x_mm = static_cast<float>(40 * std::sin(t) + channel);
  r.y_mm = static_cast<float>(-30 * std::cos(1.3 * t) - 5);
  r.z_mm = static_cast<float>(20 * std::sin(0.7 * t + 1));
  r.phi_deg = static_cast<float>(170 * std::sin(0.5 * t + channel));
  r.theta_deg = static_cast<float>(80 * std::cos(0.9 * t));
  r.rms = static_cast<float>(1 + sample % 7);
  r.extra = static_cast<float>(sample % 2);
  return r;
}

// Runs f, expects a FormatError whose message contains every one of `parts`.
inline void expectFormatError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected a FormatError";
  } catch (const protocol::FormatError& e) {
    std::string m = e.what();
    for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  }
}

// Unit axis of file angles (degrees).
inline std::array<double, 3> axisOf(double phi_deg, double theta_deg) {
  double p = phi_deg * M_PI / 180, t = theta_deg * M_PI / 180;
  return {std::cos(t) * std::cos(p), std::cos(t) * std::sin(p), std::sin(t)};
}

}  // namespace emalive::test
