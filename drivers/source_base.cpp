#include "drivers/source_base.hpp"

namespace emalive::drivers {

const char* toString(SourceState state) {
  switch (state) {
    case SourceState::Connecting: return "connecting";
    case SourceState::Streaming: return "streaming";
    case SourceState::Stalled: return "stalled";
    case SourceState::Disconnected: return "disconnected";
    case SourceState::Error: return "error";
  }
  return "unknown";
}

SourceStatus SourceBase::status() const {
  std::lock_guard<std::mutex> lock(status_mutex_);
  return status_;
}

SourceCounters SourceBase::counters() const {
  SourceCounters c;
  c.frames = frames_.load();
  c.gaps = gaps_.load();
  c.missing_frames = missing_.load();
  c.crc_errors = crc_.load();
  c.resyncs = resyncs_.load();
  c.reconnects = reconnects_.load();
  c.bytes_received = bytes_.load();
  return c;
}

void SourceBase::setStatus(SourceState state, std::string reason) {
  SourceStatus copy;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    if (status_.state == state && status_.reason == reason) return;
    status_.state = state;
    status_.reason = std::move(reason);
    copy = status_;
  }
  if (sink_) sink_->onStatus(copy);
}

void SourceBase::setStatusQuiet(SourceState state, std::string reason) {
  std::lock_guard<std::mutex> lock(status_mutex_);
  status_.state = state;
  status_.reason = std::move(reason);
}

void SourceBase::deliver(const protocol::AmpFrame& frame) {
  frames_.fetch_add(1);
  bool streaming;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    streaming = status_.state == SourceState::Streaming;
  }
  if (!streaming) setStatus(SourceState::Streaming);
  sink_->onFrame(frame);
}

void SourceBase::takeLinkCounters(const protocol::link::LinkCounters& link) {
  gaps_.store(link.gaps);
  missing_.store(link.missing_frames);
  crc_.store(link.crc_errors + link.bad_headers);
  resyncs_.store(link.resyncs);
}

}  // namespace emalive::drivers
