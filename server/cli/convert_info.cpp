#include "server/cli/convert_info.hpp"

#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/convert_formats.hpp"

namespace emalive::cli {

using protocol::SweepFormat;

FileInfo describeFile(const std::string& path, const std::string& from, double rate_hz, bool allow_nan) {
  SweepFormat format = from.empty() ? protocol::detectFormat(path) : parseSourceFormat(from);
  if (format == SweepFormat::Auto)
    throw UsageError("cannot tell the format of '" + path + "' (no known magic or extension; use --from FMT)");
  FileInfo info;
  if (protocol::isAmplitudeFormat(format)) {
    protocol::AmpReadOptions o;
    o.rate_hz = rate_hz;
    o.allow_non_finite = allow_nan;
    protocol::AmpStreamReader reader(path, format, o);
    info.header = reader.header();
  } else {
    protocol::PosReadOptions o;
    o.rate_hz = rate_hz;
    protocol::PosStreamReader reader(path, format, o);
    info.header = reader.header();
    if (!info.header.samples) {  // Carstens .txt: count (and check) every line
      std::vector<protocol::PosRecord> frame(info.header.channels);
      while (reader.next(frame.data())) {
      }
      info.header.samples = reader.samplesRead();
    }
  }
  info.samples = info.header.samples.value_or(0);
  info.duration_s = info.header.rate_hz > 0 ? static_cast<double>(info.samples) / info.header.rate_hz : 0;
  return info;
}

static std::string number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string infoText(const FileInfo& info) {
  const auto& h = info.header;
  std::string out;
  out += std::string("format: ") + protocol::formatName(h.format) + "\n";
  out += "channels: " + std::to_string(h.channels) + "\n";
  out += "rate_hz: " + number(h.rate_hz) + "\n";
  out += "samples: " + std::to_string(info.samples) + "\n";
  out += "duration_s: " + number(info.duration_s) + "\n";
  if (protocol::isAmplitudeFormat(h.format)) out += "transmitters: " + std::to_string(h.transmitters) + "\n";
  if (!h.channel_names.empty()) {
    out += "channel_names:";
    for (std::size_t i = 0; i < h.channel_names.size(); ++i) out += (i ? "," : " ") + h.channel_names[i];
    out += "\n";
  }
  for (const auto& [k, v] : h.keys) out += k + ": " + v + "\n";
  return out;
}

nlohmann::json infoJson(const FileInfo& info) {
  const auto& h = info.header;
  nlohmann::json j;
  j["format"] = protocol::formatName(h.format);
  j["channels"] = h.channels;
  j["rate_hz"] = h.rate_hz;
  j["samples"] = info.samples;
  j["duration_s"] = info.duration_s;
  if (protocol::isAmplitudeFormat(h.format)) j["transmitters"] = h.transmitters;
  if (!h.channel_names.empty()) j["channel_names"] = h.channel_names;
  nlohmann::json keys = nlohmann::json::object();
  for (const auto& [k, v] : h.keys) keys[k] = v;
  j["header"] = keys;
  return j;
}

}  // namespace emalive::cli
