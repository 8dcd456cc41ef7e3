#pragma once
// Shared state keeping of the sources: status (with a sink notification when it changes),
// counters and the device description, all readable from any thread, and the frame rate
// measured from what the device delivers. Each concrete source adds its thread.
#include <atomic>
#include <mutex>

#include "drivers/frame_source.hpp"
#include "drivers/rate_meter.hpp"
#include "protocol/link/link_decoder.hpp"

namespace emalive::drivers {

class SourceBase : public FrameSource {
 public:
  SourceStatus status() const override;
  SourceCounters counters() const override;
  SourceDevice device() const override;
  void setRealtimePriority(int priority) override { realtime_priority_ = priority; }

 protected:
  // Source thread: records the status and tells the sink if state or reason changed.
  void setStatus(SourceState state, std::string reason = {});
  // Any thread, without notifying (used by stop() after the thread has ended).
  void setStatusQuiet(SourceState state, std::string reason = {});
  // Source thread: counts and delivers one frame, switching the state to Streaming if needed,
  // and feeds the rate meter.
  void deliver(const protocol::Frame& frame);
  // Copies the link decoder's error counters into ours (link sources).
  void takeLinkCounters(const protocol::link::LinkCounters& link);
  void addReconnect() { reconnects_.fetch_add(1); }
  void addBytes(std::uint64_t n) { bytes_.fetch_add(n); }
  void addGap(std::uint64_t missing) { gaps_.fetch_add(1); missing_.fetch_add(missing); }
  void addRepeat() { repeats_.fetch_add(1); }
  void addDecodeError() { decode_errors_.fetch_add(1); }
  void addCounterReset() { counter_resets_.fetch_add(1); }
  // Replaces the device description (the measured rate is kept: it is ours).
  void setDevice(SourceDevice device);
  // Devices without a clock of their own (cs5: a counter only) measure their rate against the
  // host's arrival times instead of t_device_s. Call before start().
  void measureRateOnHostClock() { rate_on_host_clock_ = true; }
  // Restarts the rate measurement (after a reconnect or a seek).
  void resetRateMeter();

  FrameSink* sink_ = nullptr;

  // The description of a device that sends AG500 amplitude frames (12 x 6, 200 Hz) over the
  // device link (serial, USB, synth).
  static SourceDevice ag500LinkDevice(std::string model, std::string peer);

 private:
  mutable std::mutex status_mutex_;
  SourceStatus status_;
  SourceDevice device_;  // under status_mutex_
  RateMeter rate_meter_;  // source thread
  bool rate_on_host_clock_ = false;
  int realtime_priority_ = 0;
  bool priority_applied_ = false;  // source thread
  std::atomic<bool> rate_reset_{false};
  std::atomic<double> measured_rate_hz_{0.0};
  std::atomic<std::uint64_t> frames_{0}, gaps_{0}, missing_{0}, crc_{0}, resyncs_{0},
      reconnects_{0}, bytes_{0}, repeats_{0}, decode_errors_{0}, stalls_{0}, counter_resets_{0};
};

}  // namespace emalive::drivers
