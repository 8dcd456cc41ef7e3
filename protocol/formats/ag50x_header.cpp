#include "protocol/formats/ag50x_header.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/pos_record.hpp"
#include "protocol/formats/text_lines.hpp"

namespace emalive::protocol::detail {

namespace {

constexpr char kMagic[] = "AG50xDATA_V00";
constexpr std::size_t kLine1 = 15, kLine2 = 9;

std::vector<float> parseCalf(const std::string& path, std::uint64_t offset, const std::string& value) {
  // "[ c1 c2 ... c9 ]"
  std::vector<std::string_view> f;
  splitFields(value, f);
  std::vector<float> out;
  if (f.size() < 2 || f.front() != "[" || f.back() != "]")
    throw FormatError::atOffset(path, offset, "Calf_Channel_k=[ c1 ... c9 ]", quoteForMessage(value));
  for (std::size_t i = 1; i + 1 < f.size(); ++i) {
    float v;
    if (!parseFloat(f[i], v) || !std::isfinite(v))
      throw FormatError::atOffset(path, offset, "a finite calibration factor", quoteForMessage(f[i]));
    out.push_back(v);
  }
  if (out.size() != static_cast<std::size_t>(kAg50xTransmitters))
    throw FormatError::atOffset(path, offset, "9 calibration factors (one per transmitter)",
                                std::to_string(out.size()));
  return out;
}

}  // namespace

std::string formatRate(double rate_hz) {
  if (rate_hz == std::floor(rate_hz) && std::fabs(rate_hz) < 1e9)
    return std::to_string(static_cast<long long>(rate_hz));
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", rate_hz);
  for (int p = 6; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, rate_hz);
    if (std::strtod(buf, nullptr) == rate_hz) break;
  }
  return buf;
}

SweepHeader readAg50xHeader(BinaryFileReader& file, SweepFormat expected) {
  const std::string& path = file.path();
  char start[kLine1 + kLine2];
  std::size_t got = file.read(start, sizeof start);
  if (got < kLine1 || std::memcmp(start, kMagic, 13) != 0 || start[13] < '1' || start[13] > '3' ||
      start[14] != '\n')
    throw FormatError::atOffset(path, 0, "the magic line 'AG50xDATA_V001'..'V003'",
                                quoteForMessage(std::string_view(start, std::min<std::size_t>(got, kLine1))));
  SweepHeader h;
  h.version = start[13] - '0';
  long long size = 0;
  std::string_view digits(start + kLine1, got >= sizeof start ? 8 : 0);
  const bool eight_digits = digits.size() == 8 && std::all_of(digits.begin(), digits.end(), [](char c) {
    return c >= '0' && c <= '9';
  });  // parseInt64 alone would take "+0000402"
  if (got < sizeof start || start[kLine1 + 8] != '\n' || !eight_digits || !parseInt64(digits, size) || size < 0)
    throw FormatError::atOffset(path, kLine1, "the header size as 8 decimal digits and a newline",
                                quoteForMessage(std::string_view(start + kLine1, got - kLine1)));
  if (size < static_cast<long long>(sizeof start) || size > kAg50xMaxHeaderBytes)
    throw FormatError::atOffset(path, kLine1,
                                "a header size between 24 and " + std::to_string(kAg50xMaxHeaderBytes),
                                std::to_string(size));
  if (static_cast<std::uint64_t>(size) > file.size())
    throw FormatError::atOffset(path, kLine1,
                                "a header size at most the file size " + std::to_string(file.size()),
                                std::to_string(size));
  h.header_bytes = static_cast<std::uint32_t>(size);
  std::string body(static_cast<std::size_t>(size) - sizeof start, '\0');
  file.read(body.data(), body.size());
  // Content ends at the first NUL or 0x1A; the rest is padding.
  std::size_t content = body.find_first_of(std::string("\0\x1A", 2));
  if (content == std::string::npos) content = body.size();

  bool have_channels = false, have_rate = false;
  std::vector<std::pair<int, std::vector<float>>> calf;
  std::size_t pos = 0;
  while (pos < content) {
    std::size_t nl = body.find('\n', pos);
    if (nl == std::string::npos || nl > content)
      throw FormatError::atOffset(path, sizeof start + pos, "a header line ending in a newline",
                                  quoteForMessage(body.substr(pos, content - pos)));
    std::string line = body.substr(pos, nl - pos);
    std::uint64_t at = sizeof start + pos;
    pos = nl + 1;
    std::size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0)
      throw FormatError::atOffset(path, at, "a key=value header line", quoteForMessage(line));
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "NumberOfChannels") {
      long long n;
      if (!parseInt64(value, n) || n < 1 || n > 1024)
        throw FormatError::atOffset(path, at, "NumberOfChannels between 1 and 1024", quoteForMessage(value));
      h.channels = static_cast<int>(n);
      have_channels = true;
    } else if (key == "SamplingFrequencyHz") {
      double r;
      if (!parseDouble(value, r) || !saneSampleRate(r))
        throw FormatError::atOffset(path, at, "SamplingFrequencyHz between 0.1 and 100000", quoteForMessage(value));
      h.rate_hz = r;
      have_rate = true;
    } else if (key.rfind("Calf_Channel_", 0) == 0) {
      long long k;
      if (!parseInt64(std::string_view(key).substr(13), k) || k < 0 || k > 1023)
        throw FormatError::atOffset(path, at, "Calf_Channel_<channel number>", quoteForMessage(key));
      calf.emplace_back(static_cast<int>(k), parseCalf(path, at, value));
    }
    h.keys.emplace_back(std::move(key), std::move(value));
  }
  if (!have_channels)
    throw FormatError::atOffset(path, sizeof start, "a NumberOfChannels= header line", "none");
  if (!have_rate) h.rate_hz = 250;  // AG501 rate; V001 headers are not known to omit it

  bool amp = !calf.empty();
  if (expected == SweepFormat::Ag50xPos && amp)
    throw FormatError::atOffset(path, sizeof start, "a position file (no Calf_Channel_ lines)",
                                "an amplitude header");
  if (expected == SweepFormat::Ag50xAmp && !amp)
    throw FormatError::atOffset(path, sizeof start, "an amplitude file (Calf_Channel_ lines)",
                                "a position header");
  h.format = amp ? SweepFormat::Ag50xAmp : SweepFormat::Ag50xPos;
  if (amp) {
    h.transmitters = kAg50xTransmitters;
    if (calf.size() != static_cast<std::size_t>(h.channels))
      throw FormatError::atOffset(path, sizeof start,
                                  std::to_string(h.channels) + " Calf_Channel_ lines (NumberOfChannels)",
                                  std::to_string(calf.size()));
    // Channels are numbered from 0 or from 1: which one Carstens' software writes is not
    // verified, so both are accepted, as long as the numbers are consecutive.
    int base = calf.front().first;
    for (const auto& kv : calf) base = std::min(base, kv.first);
    h.calibration.assign(h.channels, {});
    for (auto& [k, v] : calf) {
      const int c = k - base;
      if (base > 1 || c >= h.channels || !h.calibration[c].empty())
        throw FormatError::atOffset(path, sizeof start,
                                    "one Calf_Channel_k line for each k = 0.." + std::to_string(h.channels - 1) +
                                        " (or 1.." + std::to_string(h.channels) + ")",
                                    "Calf_Channel_" + std::to_string(k));
      h.calibration[c] = std::move(v);
    }
  } else {
    h.transmitters = 0;
  }
  std::uint64_t frame = 4ull * h.channels * (amp ? kAg50xTransmitters : kPosValuesPerChannel);
  std::uint64_t data = file.size() - size;
  if (data % frame != 0)
    throw FormatError::atOffset(path, size + data / frame * frame,
                                "whole frames of " + std::to_string(frame) + " bytes",
                                std::to_string(data % frame) + " trailing bytes (truncated file?)");
  h.samples = data / frame;
  return h;
}

std::string ag50xHeaderBytes(const SweepHeader& in, SweepFormat format) {
  SweepHeader h = in;
  bool amp = format == SweepFormat::Ag50xAmp;
  // NumberOfChannels and SamplingFrequencyHz come first in every known file.
  if (!findKey(h, "NumberOfChannels")) h.keys.insert(h.keys.begin(), {"NumberOfChannels", ""});
  if (!findKey(h, "SamplingFrequencyHz")) h.keys.insert(h.keys.begin() + 1, {"SamplingFrequencyHz", ""});
  setKey(h, "NumberOfChannels", std::to_string(h.channels));
  setKey(h, "SamplingFrequencyHz", formatRate(h.rate_hz));
  std::string content;
  // Calf lines are kept verbatim only when there is one per channel; otherwise (a channel subset,
  // or a position file) they are dropped and, for amp files, regenerated below.
  int calf_keys = 0;
  for (const auto& kv : h.keys) calf_keys += kv.first.rfind("Calf_Channel_", 0) == 0;
  bool keep_calf = amp && calf_keys == h.channels;
  bool have_calf = false;
  for (const auto& [k, v] : h.keys) {
    bool is_calf = k.rfind("Calf_Channel_", 0) == 0;
    if (is_calf && !keep_calf) continue;
    have_calf = have_calf || is_calf;
    content += k + "=" + v + "\n";
  }
  if (amp && !have_calf) {
    for (int c = 0; c < h.channels; ++c) {
      content += "Calf_Channel_" + std::to_string(c) + "=[ ";
      for (int t = 0; t < kAg50xTransmitters; ++t) {
        float f = 1.0f;
        if (c < static_cast<int>(h.calibration.size()) && t < static_cast<int>(h.calibration[c].size()))
          f = h.calibration[c][t];
        content += formatFloat(f) + " ";
      }
      content += "]\n";
    }
  }
  std::size_t size = kLine1 + kLine2 + content.size() + 1;
  if (h.header_bytes > size) size = h.header_bytes;
  char line2[16];
  std::snprintf(line2, sizeof line2, "%08zu\n", size);
  std::string out = std::string(kMagic) + "3\n" + line2 + content;
  out.resize(size, '\0');
  return out;
}

}  // namespace emalive::protocol::detail
