#pragma once
// What `emalive info` reports about a file, computed by reading its header (and, for formats that
// do not state their length, streaming through it once).
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "protocol/formats/sweep_header.hpp"

namespace emalive::cli {

struct FileInfo {
  protocol::SweepHeader header;
  std::uint64_t samples = 0;
  double duration_s = 0;
};

// from: a format name or empty (detect). Throws UsageError / protocol::FormatError.
FileInfo describeFile(const std::string& path, const std::string& from, double rate_hz, bool allow_nan);
std::string infoText(const FileInfo& info);  // "key: value\n" lines
nlohmann::json infoJson(const FileInfo& info);

}  // namespace emalive::cli
