#pragma once
// Resynchronising decoder of the device link (link_format.hpp): feed it bytes as they arrive, in
// any split (a frame across several reads, several frames in one read), and it emits every frame
// whose header and CRC-32 check, in order. It never emits a corrupt frame: on a bad header or a
// CRC mismatch it drops one byte and searches for the next sync word, so a frame truncated by
// lost bytes costs at most that frame and the decoder locks onto the next one. Everything it
// drops is counted. No clocks and no threads: the caller stamps the receive time.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "protocol/frame.hpp"

namespace emalive::protocol::link {

struct LinkCounters {
  std::uint64_t frames = 0;          // good frames emitted
  std::uint64_t crc_errors = 0;      // complete candidate frames whose CRC-32 did not match
  std::uint64_t bad_headers = 0;     // sync word found, but version/type/length/shape wrong
  std::uint64_t resyncs = 0;         // runs of discarded bytes (lost sync, then found it again)
  std::uint64_t bytes_discarded = 0; // bytes not part of any good frame
  std::uint64_t gaps = 0;            // forward jumps of the sequence number by more than one
  std::uint64_t missing_frames = 0;  // frames skipped by those jumps (lost on the way)
  std::uint64_t seq_resets = 0;      // sequence number repeated or went backwards (device restart)
};

class LinkDecoder {
 public:
  using FrameCallback = std::function<void(const Frame&)>;

  // Appends bytes and emits, through onFrame, every good frame they complete. t_received_ns is
  // stamped on those frames (the time the bytes arrived, host steady clock).
  void feed(const std::uint8_t* data, std::size_t size, std::int64_t t_received_ns,
            const FrameCallback& onFrame);

  // Forgets buffered bytes (e.g. after a reconnect: a partial frame from before cannot continue).
  // Keeps the counters and the sequence history, so frames lost across a reconnect count as gaps.
  void discardBuffered();

  const LinkCounters& counters() const { return counters_; }
  std::size_t bufferedBytes() const { return buf_.size() - start_; }

 private:
  void discard(std::size_t n);
  std::uint64_t extendSeq(std::uint32_t wire_seq);

  std::vector<std::uint8_t> buf_;
  std::size_t start_ = 0;      // first unconsumed byte of buf_
  bool discarding_ = false;    // inside a run of discarded bytes
  bool have_seq_ = false;
  std::uint64_t last_seq_ = 0;
  LinkCounters counters_;
};

}  // namespace emalive::protocol::link
