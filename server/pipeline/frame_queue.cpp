#include "server/pipeline/frame_queue.hpp"

namespace emalive::server {

FrameQueue::FrameQueue(std::size_t capacity, OverflowPolicy policy)
    : ring_(capacity > 0 ? capacity : 1), policy_(policy) {}

bool FrameQueue::push(const protocol::Frame& frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) {
      ++dropped_;
      return false;
    }
    bool dropped = false;
    if (count_ == ring_.size()) {
      ++dropped_;
      dropped = true;
      if (policy_ == OverflowPolicy::DropNewest) return false;
      head_ = (head_ + 1) % ring_.size();  // DropOldest
      --count_;
    }
    ring_[(head_ + count_) % ring_.size()] = frame;
    ++count_;
    ++pushed_;
    if (count_ > high_water_) high_water_ = count_;
    if (dropped) {
      cv_.notify_one();
      return false;
    }
  }
  cv_.notify_one();
  return true;
}

bool FrameQueue::pop(protocol::Frame& out, std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return count_ > 0 || closed_; })) return false;
  if (count_ == 0) return false;
  out = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  return true;
}

void FrameQueue::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::size_t FrameQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_;
}
std::uint64_t FrameQueue::pushed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pushed_;
}
std::uint64_t FrameQueue::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}
std::size_t FrameQueue::highWater() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return high_water_;
}

}  // namespace emalive::server
