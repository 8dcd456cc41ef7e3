#pragma once
// Shared state keeping of the sources: status (with a sink notification when it changes) and
// counters, both readable from any thread. Each concrete source adds its thread.
#include <atomic>
#include <mutex>

#include "drivers/frame_source.hpp"
#include "protocol/link/link_decoder.hpp"

namespace emalive::drivers {

class SourceBase : public FrameSource {
 public:
  SourceStatus status() const override;
  SourceCounters counters() const override;

 protected:
  // Source thread: records the status and tells the sink if state or reason changed.
  void setStatus(SourceState state, std::string reason = {});
  // Any thread, without notifying (used by stop() after the thread has ended).
  void setStatusQuiet(SourceState state, std::string reason = {});
  // Source thread: counts and delivers one frame, switching the state to Streaming if needed.
  void deliver(const protocol::AmpFrame& frame);
  // Copies the link decoder's error counters into ours (link sources).
  void takeLinkCounters(const protocol::link::LinkCounters& link);
  void addReconnect() { reconnects_.fetch_add(1); }
  void addBytes(std::uint64_t n) { bytes_.fetch_add(n); }
  void addGap(std::uint64_t missing) { gaps_.fetch_add(1); missing_.fetch_add(missing); }

  FrameSink* sink_ = nullptr;

 private:
  mutable std::mutex status_mutex_;
  SourceStatus status_;
  std::atomic<std::uint64_t> frames_{0}, gaps_{0}, missing_{0}, crc_{0}, resyncs_{0},
      reconnects_{0}, bytes_{0};
};

}  // namespace emalive::drivers
