#pragma once
// Byte-order helpers of the RTC3D codec (NDI Wave real-time API): the packet header is always
// big-endian, a data frame's payload is in the byte order the client chose with SetByteOrder
// (big-endian by default). Floats travel as their IEEE-754 bits, so NaN payloads (a missing
// item is all 0xFF) survive a decode/encode round trip unchanged.
#include <cstdint>
#include <cstring>
#include <vector>

namespace emalive::protocol::rtc3d {

using Bytes = std::vector<std::uint8_t>;

enum class ByteOrder { BigEndian, LittleEndian };

// "BigEndian" or "LittleEndian", the spelling of the SetByteOrder command.
inline const char* toString(ByteOrder order) {
  return order == ByteOrder::BigEndian ? "BigEndian" : "LittleEndian";
}

inline std::uint32_t loadU32(const std::uint8_t* p, ByteOrder order) {
  if (order == ByteOrder::BigEndian)
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
  return (std::uint32_t(p[3]) << 24) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[1]) << 8) | std::uint32_t(p[0]);
}

inline std::uint64_t loadU64(const std::uint8_t* p, ByteOrder order) {
  const std::uint64_t a = loadU32(p, order), b = loadU32(p + 4, order);
  return order == ByteOrder::BigEndian ? (a << 32) | b : (b << 32) | a;
}

inline float loadF32(const std::uint8_t* p, ByteOrder order) {
  const std::uint32_t bits = loadU32(p, order);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

inline void appendU32(Bytes& out, std::uint32_t v, ByteOrder order) {
  if (order == ByteOrder::BigEndian) {
    out.push_back(std::uint8_t(v >> 24));
    out.push_back(std::uint8_t(v >> 16));
    out.push_back(std::uint8_t(v >> 8));
    out.push_back(std::uint8_t(v));
  } else {
    out.push_back(std::uint8_t(v));
    out.push_back(std::uint8_t(v >> 8));
    out.push_back(std::uint8_t(v >> 16));
    out.push_back(std::uint8_t(v >> 24));
  }
}

inline void appendU64(Bytes& out, std::uint64_t v, ByteOrder order) {
  const auto hi = std::uint32_t(v >> 32), lo = std::uint32_t(v);
  appendU32(out, order == ByteOrder::BigEndian ? hi : lo, order);
  appendU32(out, order == ByteOrder::BigEndian ? lo : hi, order);
}

inline void appendF32(Bytes& out, float f, ByteOrder order) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  appendU32(out, bits, order);
}

// Overwrites 4 bytes at `at` (a size field written after its contents).
inline void storeU32(Bytes& out, std::size_t at, std::uint32_t v, ByteOrder order) {
  Bytes tmp;
  tmp.reserve(4);
  appendU32(tmp, v, order);
  std::memcpy(out.data() + at, tmp.data(), 4);
}

}  // namespace emalive::protocol::rtc3d
