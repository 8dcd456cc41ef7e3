#include "drivers/replay/sweep_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "protocol/format_error.hpp"

namespace emalive::drivers {
namespace {

using protocol::FormatError;

float fromLe(const unsigned char* p) {
  std::uint32_t bits = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                       (static_cast<std::uint32_t>(p[2]) << 16) |
                       (static_cast<std::uint32_t>(p[3]) << 24);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

SweepFile::SweepFile(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw FormatError::inFile(path, "a readable .amp file", std::strerror(errno));
  if (std::fseek(file_, 0, SEEK_END) != 0)
    throw FormatError::inFile(path, "a seekable file", std::strerror(errno));
  const std::uint64_t size = static_cast<std::uint64_t>(std::ftell(file_));
  std::rewind(file_);

  char magic[9] = {};
  std::size_t got = std::fread(magic, 1, 9, file_);
  if (got == 9 && std::memcmp(magic, "AG50xDATA", 9) == 0) {
    ag50x_ = true;
    // Line 1 AG50xDATA_V00y, line 2 the header size (8 digits), then key=value lines.
    std::rewind(file_);
    std::vector<char> head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 65536)));
    head.resize(std::fread(head.data(), 1, head.size(), file_));
    std::string text(head.begin(), head.end());
    std::size_t l1 = text.find('\n');
    std::size_t l2 = l1 == std::string::npos ? std::string::npos : text.find('\n', l1 + 1);
    if (l2 == std::string::npos)
      throw FormatError::atOffset(path, 0, "AG50x header lines 1-2 (magic, header size)", "no line ends");
    std::string size_line = text.substr(l1 + 1, l2 - l1 - 1);
    if (!size_line.empty() && size_line.back() == '\r') size_line.pop_back();
    char* end = nullptr;
    unsigned long long hb = std::strtoull(size_line.c_str(), &end, 10);
    if (size_line.empty() || *end != '\0' || hb < l2 + 1 || hb > size)
      throw FormatError::atOffset(path, l1 + 1, "header size in bytes (8 digits, within the file)",
                                  "'" + size_line + "'");
    header_bytes_ = hb;
    std::string header = text.substr(0, std::min<std::size_t>(text.size(), hb));
    bool calf = header.find("Calf_Channel_") != std::string::npos;
    if (!calf)
      throw FormatError::inFile(path, "an AG50x .amp file (Calf_Channel_k lines)",
                                "an AG50x header without them (a .pos file?)");
    auto value = [&](const std::string& key) -> std::string {
      std::size_t at = header.find("\n" + key + "=");
      if (at == std::string::npos) return {};
      std::size_t from = at + key.size() + 2;
      std::size_t to = header.find_first_of("\r\n", from);
      return header.substr(from, to == std::string::npos ? std::string::npos : to - from);
    };
    std::string ch = value("NumberOfChannels");
    std::size_t ch_at = header.find("NumberOfChannels=");
    channels_ = std::atoi(ch.c_str());
    if (channels_ <= 0 || channels_ > 64)
      throw FormatError::atOffset(path, ch_at == std::string::npos ? 0 : ch_at,
                                  "NumberOfChannels=N (1..64)", "'" + ch + "'");
    transmitters_ = 9;
    std::string rate = value("SamplingFrequencyHz");
    rate_hz_ = rate.empty() ? 0.0 : std::atof(rate.c_str());
  }
  const std::uint64_t record = 4ull * static_cast<std::uint64_t>(channels_ * transmitters_);
  const std::uint64_t data = size - header_bytes_;
  if (data % record != 0)
    throw FormatError::atOffset(path, size - data % record,
                                "whole samples of " + std::to_string(record) + " bytes",
                                std::to_string(data % record) + " trailing bytes");
  samples_ = data / record;
  if (std::fseek(file_, static_cast<long>(header_bytes_), SEEK_SET) != 0)
    throw FormatError::inFile(path, "a seekable file", std::strerror(errno));
}

SweepFile::~SweepFile() {
  if (file_) std::fclose(file_);
}

void SweepFile::read(std::uint64_t index, protocol::AmpFrame& frame) {
  const std::size_t record = 4u * static_cast<std::size_t>(channels_ * transmitters_);
  if (index != next_index_) {
    if (std::fseek(file_, static_cast<long>(header_bytes_ + index * record), SEEK_SET) != 0)
      throw FormatError::inFile(path_, "a seekable file", std::strerror(errno));
  }
  unsigned char buf[4 * 64 * 9];
  if (std::fread(buf, 1, record, file_) != record) {
    next_index_ = std::numeric_limits<std::uint64_t>::max();
    throw FormatError::atOffset(path_, header_bytes_ + index * record,
                                "a whole sample of " + std::to_string(record) + " bytes",
                                "end of file (truncated while open?)");
  }
  next_index_ = index + 1;
  frame.valid_mask = 0;
  for (int c = 0; c < protocol::kAg500Channels; ++c) {
    bool valid = c < channels_;
    for (int t = 0; t < protocol::kAg500Transmitters; ++t) {
      float v = valid ? fromLe(buf + 4 * (c * transmitters_ + t))
                      : std::numeric_limits<float>::quiet_NaN();
      frame.amp[6 * c + t] = v;
    }
    if (valid) {
      for (int t = 0; t < protocol::kAg500Transmitters; ++t)
        if (!std::isfinite(frame.amp[6 * c + t])) valid = false;
    }
    if (valid) frame.valid_mask |= static_cast<std::uint16_t>(1u << c);
  }
}

}  // namespace emalive::drivers
