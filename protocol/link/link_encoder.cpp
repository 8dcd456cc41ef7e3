#include "protocol/link/link_encoder.hpp"

#include <cmath>
#include <cstring>

namespace emalive::protocol::link {
namespace {

void putU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putU64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

EncodedFrame encodeFrame(const Frame& frame) {
  EncodedFrame b{};
  std::memcpy(b.data(), kSync, 4);
  b[4] = kVersion;
  b[5] = kTypeAmpFrame;
  putU16(&b[6], static_cast<std::uint16_t>(kBodySize));
  putU32(&b[8], static_cast<std::uint32_t>(frame.seq));
  double t_us = std::round(frame.t_device_s * 1e6);
  putU64(&b[12], t_us > 0.0 ? static_cast<std::uint64_t>(t_us) : 0u);
  putU16(&b[20], static_cast<std::uint16_t>(frame.valid_mask & kValidMaskBits));
  b[22] = static_cast<std::uint8_t>(kAg500Channels);
  b[23] = static_cast<std::uint8_t>(kAg500Transmitters);
  for (int i = 0; i < kAg500ValuesPerFrame; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &frame.amp[i], 4);
    putU32(&b[kAmpOffset + 4 * i], bits);
  }
  putU32(&b[kHeaderSize + kBodySize], crc32(&b[4], kHeaderSize - 4 + kBodySize));
  return b;
}

void appendFrame(const Frame& frame, std::vector<std::uint8_t>& out) {
  EncodedFrame b = encodeFrame(frame);
  out.insert(out.end(), b.begin(), b.end());
}

}  // namespace emalive::protocol::link
