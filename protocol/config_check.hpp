#pragma once
// Range checks for configuration values, shared by every part's validate(): each throws
// FormatError naming the file and the dotted key ("limits.max_clients") with the allowed range
// and the value found, the same message for a JSON file and for a command-line flag.
#include <cstdint>
#include <sstream>
#include <string>

#include "protocol/format_error.hpp"

namespace emalive::protocol {

inline std::string formatNumber(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// lo <= value <= hi (NaN fails).
inline void requireInRange(const std::string& file, const std::string& key, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    throw FormatError::inFile(file, "key '" + key + "': a number in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]",
                              formatNumber(value));
}

inline void requireIntegerInRange(const std::string& file, const std::string& key, std::int64_t value,
                                  std::int64_t lo, std::int64_t hi) {
  if (value < lo || value > hi)
    throw FormatError::inFile(file,
                              "key '" + key + "': an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                              std::to_string(value));
}

}  // namespace emalive::protocol
