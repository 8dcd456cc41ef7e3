#include "server/cli/convert_formats.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <numeric>

#include "protocol/format_error.hpp"
#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/frame.hpp"
#include "server/cli/cli_support.hpp"

namespace emalive::cli {

using protocol::SweepFormat;
using protocol::SweepHeader;

namespace {
// Deletes a half-written output when conversion fails, so no truncated file is left behind.
struct RemoveOnError {
  std::string path;
  bool armed = true;
  ~RemoveOnError() {
    std::error_code ec;
    if (armed) std::filesystem::remove(path, ec);
  }
};
AmpToPosConverter& ampToPosConverter() {
  static AmpToPosConverter converter;
  return converter;
}
}  // namespace

void setAmpToPosConverter(AmpToPosConverter converter) { ampToPosConverter() = std::move(converter); }

TargetFormat parseTargetFormat(const std::string& name) {
  TargetFormat t;
  t.name = name;
  if (name == "ag500-amp") t.format = SweepFormat::Ag500Amp;
  else if (name == "ag50x-amp") t.format = SweepFormat::Ag50xAmp;
  else if (name == "ag500-pos") t.format = SweepFormat::Ag500Pos;
  else if (name == "ag50x-pos") t.format = SweepFormat::Ag50xPos;
  else if (name == "txt") t.format = SweepFormat::CarstensTxt;
  else if (name == "est") t.format = SweepFormat::EstTrack;
  else if (name == "est-ascii") t.format = SweepFormat::EstTrack, t.pos.est_ascii = true;
  else if (name == "est-be") t.format = SweepFormat::EstTrack, t.pos.est_big_endian = true;
  else if (name == "bvh") t.format = SweepFormat::Bvh;
  else if (name == "bvh-single") t.format = SweepFormat::Bvh, t.pos.bvh_single_root = true;
  else
    throw UsageError("unknown output format '" + name +
                     "' (ag500-amp, ag50x-amp, ag500-pos, ag50x-pos, txt, est, est-ascii, est-be, bvh, bvh-single)");
  return t;
}

SweepFormat parseSourceFormat(const std::string& name) {
  if (name == "ag500-amp") return SweepFormat::Ag500Amp;
  if (name == "ag50x-amp") return SweepFormat::Ag50xAmp;
  if (name == "ag500-pos") return SweepFormat::Ag500Pos;
  if (name == "ag50x-pos") return SweepFormat::Ag50xPos;
  if (name == "txt") return SweepFormat::CarstensTxt;
  if (name == "est" || name == "est-ascii" || name == "est-be") return SweepFormat::EstTrack;
  if (name == "bvh" || name == "bvh-single") return SweepFormat::Bvh;
  throw UsageError("unknown input format '" + name + "' (ag500-amp, ag50x-amp, ag500-pos, ag50x-pos, txt, est, bvh)");
}

TargetFormat defaultTarget(const std::string& out_path, const SweepHeader& in) {
  switch (protocol::formatForExtension(out_path)) {
    case SweepFormat::Ag500Amp:
      return parseTargetFormat(in.format == SweepFormat::Ag50xAmp ? "ag50x-amp" : "ag500-amp");
    case SweepFormat::Ag500Pos:
      // AG500 data (positions, or amplitudes solved) stays AG500; anything else becomes AG50x.
      return parseTargetFormat(in.format == SweepFormat::Ag500Pos || in.format == SweepFormat::Ag500Amp ? "ag500-pos"
                                                                                                     : "ag50x-pos");
    case SweepFormat::CarstensTxt: return parseTargetFormat("txt");
    case SweepFormat::EstTrack: return parseTargetFormat("est");
    case SweepFormat::Bvh: return parseTargetFormat("bvh");
    default:
      throw UsageError("cannot tell the output format from '" + out_path +
                       "' (use .amp .pos .txt .ema .est .bvh or --to FMT)");
  }
}

std::vector<int> parseChannelList(const std::string& text, int max_channel) {
  std::vector<int> out;
  std::size_t i = 0;
  auto number = [&](std::size_t& j) {
    std::size_t s = j;
    long v = 0;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j])) && j - s < 6) v = v * 10 + (text[j++] - '0');
    if (j == s) throw UsageError("--channels: expected a channel number at '" + text.substr(s) + "' in '" + text + "'");
    if (v < 1 || v > max_channel)
      throw UsageError("--channels: channel " + std::to_string(v) + " is outside 1.." + std::to_string(max_channel));
    return static_cast<int>(v);
  };
  while (i < text.size()) {
    int a = number(i), b = a;
    if (i < text.size() && text[i] == '-') {
      ++i;
      b = number(i);
      if (b < a) throw UsageError("--channels: empty range " + std::to_string(a) + "-" + std::to_string(b));
    }
    for (int c = a; c <= b; ++c) out.push_back(c - 1);
    if (i < text.size()) {
      if (text[i] != ',') throw UsageError("--channels: expected ',' or '-' in '" + text + "'");
      ++i;
    }
  }
  if (out.empty()) throw UsageError("--channels: no channels in '" + text + "'");
  return out;
}

std::vector<std::string> parseNameList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string name = text.substr(start, comma - start);
    if (name.empty()) throw UsageError("--names: empty sensor name in '" + text + "'");
    out.push_back(name);
    start = comma + 1;
  }
  return out;
}

SweepHeader outputHeader(const SweepHeader& in, const TargetFormat& target, const std::vector<int>& channels,
                         const std::vector<std::string>& names) {
  SweepHeader h = in;
  h.format = target.format;
  bool subset = channels.size() != static_cast<std::size_t>(in.channels) ||
                !std::is_sorted(channels.begin(), channels.end()) || (!channels.empty() && channels[0] != 0);
  h.channels = static_cast<int>(channels.size());
  bool same_family = (in.format == SweepFormat::Ag50xAmp || in.format == SweepFormat::Ag50xPos) &&
                     (target.format == SweepFormat::Ag50xAmp || target.format == SweepFormat::Ag50xPos);
  if (!same_family) {
    h.keys.clear();  // another format's header lines mean nothing in this one
    h.header_bytes = 0;
  }
  if (subset) {
    h.header_bytes = 0;
    h.keys.erase(std::remove_if(h.keys.begin(), h.keys.end(),
                                [](const auto& kv) { return kv.first.rfind("Calf_Channel_", 0) == 0; }),
                 h.keys.end());
    std::vector<std::vector<float>> cal;
    std::vector<std::string> nm;
    for (int c : channels) {
      if (c < static_cast<int>(in.calibration.size())) cal.push_back(in.calibration[c]);
      if (c < static_cast<int>(in.channel_names.size())) nm.push_back(in.channel_names[c]);
    }
    h.calibration = cal;
    h.channel_names = nm.size() == channels.size() ? nm : std::vector<std::string>{};
  }
  if (!names.empty()) {
    if (names.size() != channels.size())
      throw UsageError("--names gives " + std::to_string(names.size()) + " names for " +
                       std::to_string(channels.size()) + " output channels");
    h.channel_names = names;
  }
  if (!protocol::isAmplitudeFormat(target.format)) h.transmitters = 0;
  return h;
}

std::uint64_t convertFile(const std::string& in, const std::string& out, const ConvertOptions& options) {
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && std::filesystem::exists(in, ec) && std::filesystem::equivalent(in, out, ec))
    throw UsageError("input and output are the same file: " + in);
  SweepFormat from = options.from == SweepFormat::Auto ? protocol::detectFormat(in) : options.from;
  if (from == SweepFormat::Auto)
    throw UsageError("cannot tell the input format of '" + in + "' (no known magic or extension; use --from FMT)");

  if (protocol::isAmplitudeFormat(from)) {
    protocol::AmpReadOptions ro;
    ro.allow_non_finite = options.allow_non_finite_amp;
    ro.rate_hz = options.rate_hz;
    protocol::AmpStreamReader reader(in, from, ro);
    const SweepHeader& ih = reader.header();
    TargetFormat target = options.to.empty() ? defaultTarget(out, ih) : parseTargetFormat(options.to);
    if (!protocol::isAmplitudeFormat(target.format) && ampToPosConverter()) {
      target.pos.txt_decimals = options.txt_decimals;
      return ampToPosConverter()(in, out, options, target);
    }
    if (!protocol::isAmplitudeFormat(target.format))
      throw UsageError("converting amplitudes (" + std::string(protocol::formatName(ih.format)) + ") to positions (" +
                       target.name + ") needs the solver: use 'emalive solve " + in + " " + out + "'");
    std::vector<int> channels(ih.channels);
    std::iota(channels.begin(), channels.end(), 0);
    if (!options.channels.empty()) channels = parseChannelList(options.channels, ih.channels);
    std::vector<std::string> names = options.names.empty() ? std::vector<std::string>{} : parseNameList(options.names);
    SweepHeader oh = outputHeader(ih, target, channels, names);
    if (target.format == SweepFormat::Ag500Amp && (oh.channels != protocol::kAg500Channels || oh.transmitters != 6))
      throw UsageError("ag500-amp holds 12 channels x 6 transmitters; the input gives " + std::to_string(oh.channels) +
                       " x " + std::to_string(oh.transmitters));
    if (target.format == SweepFormat::Ag50xAmp && oh.transmitters != 9)
      throw UsageError("ag50x-amp holds 9 transmitters per channel; the input has " + std::to_string(oh.transmitters));
    protocol::AmpStreamWriter writer(out, oh);
    RemoveOnError guard{out};
    const std::size_t per = static_cast<std::size_t>(ih.transmitters);
    std::vector<float> frame(per * ih.channels), picked(per * channels.size());
    while (reader.next(frame.data())) {
      for (std::size_t i = 0; i < channels.size(); ++i)
        std::copy_n(frame.begin() + per * channels[i], per, picked.begin() + per * i);
      writer.write(picked.data());
    }
    writer.close();
    guard.armed = false;
    return writer.samplesWritten();
  }

  protocol::PosReadOptions ro;
  ro.rate_hz = options.rate_hz;
  protocol::PosStreamReader reader(in, from, ro);
  const SweepHeader& ih = reader.header();
  TargetFormat target = options.to.empty() ? defaultTarget(out, ih) : parseTargetFormat(options.to);
  if (protocol::isAmplitudeFormat(target.format))
    throw UsageError("cannot convert positions (" + std::string(protocol::formatName(ih.format)) +
                     ") to amplitudes (" + target.name + "); 'emalive simulate' synthesises amplitudes");
  target.pos.txt_decimals = options.txt_decimals;
  std::vector<int> channels(ih.channels);
  std::iota(channels.begin(), channels.end(), 0);
  if (!options.channels.empty()) channels = parseChannelList(options.channels, ih.channels);
  std::vector<std::string> names = options.names.empty() ? std::vector<std::string>{} : parseNameList(options.names);
  SweepHeader oh = outputHeader(ih, target, channels, names);
  if (target.format == SweepFormat::Ag500Pos && oh.channels != protocol::kAg500Channels)
    throw UsageError("ag500-pos holds exactly 12 channels; the output would have " + std::to_string(oh.channels) +
                     " (pick 12 with --channels, or write ag50x-pos)");
  protocol::PosStreamWriter writer(out, oh, target.pos);
  RemoveOnError guard{out};
  std::vector<protocol::PosRecord> frame(ih.channels), picked(channels.size());
  while (reader.next(frame.data())) {
    for (std::size_t i = 0; i < channels.size(); ++i) picked[i] = frame[channels[i]];
    writer.write(picked.data());
  }
  writer.close();
  guard.armed = false;
  return writer.samplesWritten();
}

}  // namespace emalive::cli
