// Fuzz target of the device-link decoder. Differential check against a deliberately naive
// reference (at each offset: a valid frame is taken whole, otherwise move one byte on): the
// decoder, fed the same bytes in arbitrary splits, must emit exactly the reference's frames, so
// it never emits a corrupt frame and always resynchronises. Counters must add up.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "protocol/link/link_decoder.hpp"
#include "protocol/link/link_format.hpp"

using namespace emalive::protocol;
using namespace emalive::protocol::link;

namespace {

struct RefFrame {
  std::uint32_t seq;
  std::uint64_t t_us;
  std::uint16_t mask;
  const std::uint8_t* amp;
};

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

bool validAt(const std::uint8_t* p) {
  return std::memcmp(p, kSync, 4) == 0 && p[4] == kVersion && p[5] == kTypeAmpFrame &&
         (p[6] | (p[7] << 8)) == static_cast<int>(kBodySize) &&
         crc32(p + 4, kHeaderSize - 4 + kBodySize) == le32(p + kHeaderSize + kBodySize) && p[22] == 12 &&
         p[23] == 6 && (p[21] & 0xF0) == 0;
}

std::vector<RefFrame> reference(const std::uint8_t* data, std::size_t size) {
  std::vector<RefFrame> out;
  std::size_t i = 0;
  while (i + kFrameSize <= size) {
    if (validAt(data + i)) {
      const std::uint8_t* p = data + i;
      out.push_back({le32(p + 8), le32(p + 12) | (static_cast<std::uint64_t>(le32(p + 16)) << 32),
                     static_cast<std::uint16_t>(p[20] | (p[21] << 8)), p + kAmpOffset});
      i += kFrameSize;
    } else {
      ++i;
    }
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<RefFrame> want = reference(data, size);
  LinkDecoder decoder;
  std::vector<Frame> got;
  // Split the input into reads of pseudo-random sizes (1..1024) derived from its first byte.
  std::uint32_t state = size > 0 ? data[0] * 2654435761u + 1 : 1;
  std::size_t at = 0;
  while (at < size) {
    state = state * 1103515245u + 12345u;
    std::size_t n = 1 + (state >> 16) % 1024;
    if (n > size - at) n = size - at;
    decoder.feed(data + at, n, 0, [&](const Frame& f) { got.push_back(f); });
    at += n;
  }
  if (got.size() != want.size()) std::abort();
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Frame& f = got[k];
    const RefFrame& r = want[k];
    if (static_cast<std::uint32_t>(f.seq) != r.seq) std::abort();
    if (f.t_device_s != static_cast<double>(r.t_us) * 1e-6) std::abort();
    if (f.valid_mask != r.mask) std::abort();
    for (int i = 0; i < kAg500ValuesPerFrame; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, &f.amp[i], 4);
      if (bits != le32(r.amp + 4 * i)) std::abort();
    }
  }
  const LinkCounters& c = decoder.counters();
  if (c.frames != got.size()) std::abort();
  if (c.bytes_discarded + c.frames * kFrameSize + decoder.bufferedBytes() != size) std::abort();
  if (decoder.bufferedBytes() >= kFrameSize) std::abort();  // never sits on a decidable frame
  return 0;
}
