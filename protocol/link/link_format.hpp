#pragma once
// The emalive device link, version 1: how one Frame travels over a byte stream (serial line,
// USB bulk endpoint, PTY). Documented byte by byte in docs/device-link.md; this header is the
// single source of the numbers. All multi-byte fields are little-endian.
//
//   offset size field
//   0      4    sync word A5 5A C3 3C
//   4      1    version (1)
//   5      1    type (1 = amplitude frame)
//   6      2    body length in bytes (304 for version 1, type 1)
//   8      4    sequence number (u32, wraps; the decoder extends it to 64 bits)
//   12     8    device timestamp (u64 microseconds since the sweep started)
//   20     2    channel validity bits (bit c = channel c valid; bits 12..15 zero)
//   22     1    channels (12)
//   23     1    transmitters (6)
//   24     288  amplitudes, 72 float32, value (channel c, transmitter t) at 24 + 4 (6 c + t)
//   312    4    CRC-32 (IEEE 802.3, zlib's crc32) of bytes 4..311
//   316         end of frame
#include <cstddef>
#include <cstdint>

namespace emalive::protocol::link {

constexpr std::uint8_t kSync[4] = {0xA5, 0x5A, 0xC3, 0x3C};
constexpr std::uint8_t kVersion = 1;
constexpr std::uint8_t kTypeAmpFrame = 1;
constexpr std::size_t kHeaderSize = 8;       // sync + version + type + length
constexpr std::size_t kBodySize = 304;       // seq .. amplitudes
constexpr std::size_t kCrcSize = 4;
constexpr std::size_t kFrameSize = kHeaderSize + kBodySize + kCrcSize;  // 316
constexpr std::size_t kAmpOffset = 24;
constexpr std::uint16_t kValidMaskBits = 0x0FFF;

// CRC-32 (IEEE, as zlib's crc32) of a byte range.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

}  // namespace emalive::protocol::link
