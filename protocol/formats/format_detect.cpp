#include "protocol/formats/format_detect.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string_view>

#include "protocol/formats/ag50x_header.hpp"

namespace emalive::protocol {

namespace {

std::string peek(detail::BinaryFileReader& file, std::size_t n) {
  std::string head(n, '\0');
  file.seek(0);
  head.resize(file.read(head.data(), n));
  file.seek(0);
  return head;
}

SweepFormat fromMagic(const std::string& head) {
  if (head.rfind("AG50xDATA_V00", 0) == 0) {
    // The Calf lines sit inside the stated header size (always a few KiB at most in practice).
    return head.find("Calf_Channel_") != std::string::npos ? SweepFormat::Ag50xAmp : SweepFormat::Ag50xPos;
  }
  if (head.rfind("EST_File", 0) == 0) return SweepFormat::EstTrack;
  std::size_t i = 0;
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  std::string word = head.substr(i, 9);
  std::transform(word.begin(), word.end(), word.begin(), [](unsigned char c) { return std::toupper(c); });
  if (word == "HIERARCHY") return SweepFormat::Bvh;
  return SweepFormat::Auto;
}

}  // namespace

SweepFormat formatForExtension(const std::string& path) {
  std::size_t dot = path.find_last_of('.');
  std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return SweepFormat::Auto;
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "amp") return SweepFormat::Ag500Amp;
  if (ext == "pos") return SweepFormat::Ag500Pos;
  if (ext == "txt") return SweepFormat::CarstensTxt;
  if (ext == "ema" || ext == "est") return SweepFormat::EstTrack;
  if (ext == "bvh") return SweepFormat::Bvh;
  return SweepFormat::Auto;
}

SweepFormat sniffBinaryFormat(detail::BinaryFileReader& file, SweepFormat fallback) {
  std::string head = peek(file, 13);
  if (head != "AG50xDATA_V00") return fallback;
  // Read the stated header (bounded) to look for Calf lines.
  head = peek(file, 24);
  std::size_t size = 0;
  if (head.size() == 24) size = std::strtoul(head.c_str() + 15, nullptr, 10);
  size = std::min<std::size_t>(std::max<std::size_t>(size, 24), detail::kAg50xMaxHeaderBytes);
  return fromMagic(peek(file, size));
}

SweepFormat detectFormat(const std::string& path) {
  detail::BinaryFileReader file(path);
  SweepFormat f = sniffBinaryFormat(file, SweepFormat::Auto);
  if (f != SweepFormat::Auto) return f;
  f = fromMagic(peek(file, 64));
  if (f != SweepFormat::Auto) return f;
  return formatForExtension(path);
}

}  // namespace emalive::protocol
