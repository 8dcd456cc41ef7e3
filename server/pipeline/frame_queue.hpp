#pragma once
// The bounded queue between a source's acquisition thread and processing (or the recorder).
// push() never waits for the consumer: when the queue is full it applies the overflow policy and
// counts the frame it dropped, so a slow consumer (a slow disk, a busy solver) costs frames,
// counted, but never stalls acquisition. pop() waits, with a timeout.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

#include "protocol/frame.hpp"

namespace emalive::server {

enum class OverflowPolicy {
  DropNewest,  // keep what is queued, drop the incoming frame (recording: a clean gap)
  DropOldest,  // drop the oldest queued frame (live display: freshest data wins)
};

class FrameQueue {
 public:
  FrameQueue(std::size_t capacity, OverflowPolicy policy);

  // Never blocks beyond a short lock. Returns false if a frame was dropped.
  bool push(const protocol::Frame& frame);
  // Waits up to timeout for a frame; false on timeout or when closed and empty.
  bool pop(protocol::Frame& out, std::chrono::nanoseconds timeout);
  // Ends waiting in pop(); push() after close() drops (and counts) the frame.
  void close();

  std::size_t capacity() const { return ring_.size(); }
  std::size_t size() const;
  std::uint64_t pushed() const;   // frames accepted
  std::uint64_t dropped() const;  // frames lost to overflow (or pushed after close)
  std::size_t highWater() const;  // largest size seen

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<protocol::Frame> ring_;
  OverflowPolicy policy_;
  std::size_t head_ = 0;  // next to pop
  std::size_t count_ = 0;
  std::size_t high_water_ = 0;
  std::uint64_t pushed_ = 0;
  std::uint64_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace emalive::server
