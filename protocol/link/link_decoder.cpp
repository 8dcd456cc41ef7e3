#include "protocol/link/link_decoder.hpp"

#include <cstring>

#include "protocol/link/link_format.hpp"

namespace emalive::protocol::link {
namespace {

std::uint16_t getU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint64_t getU64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(getU32(p)) | (static_cast<std::uint64_t>(getU32(p + 4)) << 32);
}

// Offset of the first full sync word in p[0, n), or, failing that, of a sync prefix that runs
// into the end (it may complete with the next read), or n.
std::size_t findSync(const std::uint8_t* p, std::size_t n) {
  std::size_t i = 0;
  while (i < n) {
    const void* hit = std::memchr(p + i, kSync[0], n - i);
    if (!hit) return n;
    i = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - p);
    std::size_t m = n - i < 4 ? n - i : 4;
    if (std::memcmp(p + i, kSync, m) == 0) return i;
    ++i;
  }
  return n;
}

}  // namespace

void LinkDecoder::discard(std::size_t n) {
  if (n == 0) return;
  if (!discarding_) ++counters_.resyncs;
  discarding_ = true;
  counters_.bytes_discarded += n;
  start_ += n;
}

void LinkDecoder::discardBuffered() {
  discard(buf_.size() - start_);
  buf_.clear();
  start_ = 0;
}

std::uint64_t LinkDecoder::extendSeq(std::uint32_t wire_seq) {
  if (!have_seq_) {
    have_seq_ = true;
    last_seq_ = wire_seq;
    return last_seq_;
  }
  std::uint32_t diff = wire_seq - static_cast<std::uint32_t>(last_seq_);
  if (diff != 0 && diff < 0x80000000u) {
    if (diff > 1) {
      ++counters_.gaps;
      counters_.missing_frames += diff - 1;
    }
    last_seq_ += diff;
  } else {
    // Repeated or backwards: the device restarted its counter. Start again from the wire value.
    ++counters_.seq_resets;
    last_seq_ = wire_seq;
  }
  return last_seq_;
}

void LinkDecoder::feed(const std::uint8_t* data, std::size_t size, std::int64_t t_received_ns,
                       const FrameCallback& onFrame) {
  // Compact before growing: consumed bytes at the front are dead.
  if (start_ > 0 && (start_ == buf_.size() || start_ >= 4096)) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  if (size > 0) buf_.insert(buf_.end(), data, data + size);

  for (;;) {
    const std::size_t avail = buf_.size() - start_;
    const std::uint8_t* p = buf_.data() + start_;
    if (avail == 0) break;
    std::size_t at = findSync(p, avail);
    if (at > 0) {
      discard(at);
      continue;
    }
    if (avail < kHeaderSize) break;  // sync (or its prefix) at the front: wait for more
    if (p[4] != kVersion || p[5] != kTypeAmpFrame || getU16(p + 6) != kBodySize) {
      ++counters_.bad_headers;
      discard(1);
      continue;
    }
    if (avail < kFrameSize) break;
    std::uint32_t want = getU32(p + kHeaderSize + kBodySize);
    if (crc32(p + 4, kHeaderSize - 4 + kBodySize) != want) {
      ++counters_.crc_errors;
      discard(1);
      continue;
    }
    std::uint16_t mask = getU16(p + 20);
    if (p[22] != kAg500Channels || p[23] != kAg500Transmitters || (mask & ~kValidMaskBits) != 0) {
      ++counters_.bad_headers;
      discard(1);
      continue;
    }
    Frame f;
    f.seq = extendSeq(getU32(p + 8));
    f.t_device_s = static_cast<double>(getU64(p + 12)) * 1e-6;
    f.t_received_ns = t_received_ns;
    f.valid_mask = mask;
    for (int i = 0; i < kAg500ValuesPerFrame; ++i) {
      std::uint32_t bits = getU32(p + kAmpOffset + 4 * i);
      std::memcpy(&f.amp[i], &bits, 4);
    }
    start_ += kFrameSize;
    discarding_ = false;
    ++counters_.frames;
    onFrame(f);
  }
}

}  // namespace emalive::protocol::link
