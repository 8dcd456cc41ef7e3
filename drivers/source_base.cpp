#include "drivers/source_base.hpp"

#include <cstdio>

#include "drivers/thread_priority.hpp"
#include "server/log/log.hpp"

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
  c.repeats = repeats_.load();
  c.decode_errors = decode_errors_.load();
  c.stalls = stalls_.load();
  c.counter_resets = counter_resets_.load();
  return c;
}

SourceDevice SourceBase::device() const {
  SourceDevice d;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    d = device_;
  }
  d.measured_rate_hz = measured_rate_hz_.load();
  return d;
}

void SourceBase::setDevice(SourceDevice device) {
  std::lock_guard<std::mutex> lock(status_mutex_);
  device_ = std::move(device);
}

SourceDevice SourceBase::ag500LinkDevice(std::string model, std::string peer) {
  SourceDevice d;
  d.model = std::move(model);
  d.layout = "12 sensors x 6 transmitters";
  d.frames = protocol::toString(protocol::FrameKind::Amplitudes);
  d.sensors = protocol::kAg500Channels;
  d.transmitters = protocol::kAg500Transmitters;
  d.nominal_rate_hz = protocol::kAg500RateHz;
  d.peer = std::move(peer);
  return d;
}

void SourceBase::resetRateMeter() { rate_reset_ = true; }

void SourceBase::setStatus(SourceState state, std::string reason) {
  SourceStatus copy;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    if (status_.state == state && status_.reason == reason) return;
    if (state == SourceState::Stalled && status_.state != SourceState::Stalled) stalls_.fetch_add(1);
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

void SourceBase::deliver(const protocol::Frame& frame) {
  if (!priority_applied_) {
    priority_applied_ = true;
    if (const std::string why = setCurrentThreadRealtime(realtime_priority_); !why.empty())
      logging::logf(logging::Level::Warn, "source: the source's thread keeps normal scheduling (%s)", why.c_str());
  }
  frames_.fetch_add(1);
  if (rate_reset_.exchange(false)) rate_meter_.reset();
  const double t = rate_on_host_clock_ ? static_cast<double>(frame.t_received_ns) * 1e-9 : frame.t_device_s;
  if (rate_meter_.add(frame.seq, t)) measured_rate_hz_ = rate_meter_.rateHz();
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
