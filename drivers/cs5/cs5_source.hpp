#pragma once
// cs5: the Carstens cs5recorder real-time server (AG500, AG501) as a frame source
// (../shared/spec/devices.md §1, docs/devices.md). Built on TcpDeviceSource (connect, watchdogs,
// reconnect); this class speaks the protocol:
//
//   - on connect: read the greeting (`200 Welcome`; non-2xx: drop), send `data` and learn the
//     layout from the reply's size (Cs5ClientStream: 3120 bytes, or a 30 ms quiet period after
//     at least 960); another size is a decode error naming it, and the connection is dropped;
//   - then poll `data` at poll_hz, one request in flight, on an absolute schedule (tick k at
//     t0 + k / poll_hz; ticks missed while a reply was late are skipped, not caught up); each
//     reply must be exactly the layout's size; more bytes = decode error, reconnect;
//   - the device is polled, not pushed: a reply with the counter of the previous one is a repeat
//     (dropped, counted); a counter that skips k values is a gap of k missing frames; a counter
//     that goes back is a restarted device (counted; seq keeps increasing); an all-zero reply is
//     "no sample yet" (dropped). seq = the rebased counter, kept across reconnections, so frames
//     lost while disconnected show as a gap;
//   - t_device_s = seq / rate (rate= option, else 200 Hz AG500, 250 Hz AG501): the device has no
//     clock; the measured rate is counter steps per host second;
//   - frames: AG500 layout -> Amplitudes (use=amplitudes) or Poses (use=positions); AG501
//     layouts -> always Poses, with the amplitudes kept in the frame for the recording;
//   - a reply that does not come within silence_ms: the base's silence watchdog reconnects.
//     Nothing waits on the peer: stop() returns promptly whatever it does.
// stop() sends no goodbye (`exit` is unverified and might end more than this connection).
#include <asio/steady_timer.hpp>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>

#include "drivers/frame_source.hpp"
#include "drivers/net/tcp_device_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/device/cs5_client_stream.hpp"
#include "protocol/device/cs5_snapshot.hpp"

namespace emalive::drivers {

// How long the probe reply may pause before it counts as complete (after at least 960 bytes).
constexpr int kCs5ProbeQuietMs = 30;

class Cs5Source : public TcpDeviceSource {
 public:
  explicit Cs5Source(Cs5Options options);
  ~Cs5Source() override;

  // options.rate_hz, else the layout's default once the layout is known, else 0.
  double rateHz() const override { return rate_hz_.load(); }
  // `data` requests sent so far (the probe included), for the polling figures.
  std::uint64_t pollsSent() const { return polls_.load(); }

 protected:
  void onConnected() override;
  void onBytes(const std::uint8_t* data, std::size_t n) override;
  void onDisconnected() override;
  void onStopping() override { stopping_ = true; }

 private:
  using Clock = std::chrono::steady_clock;

  void handle(const protocol::Cs5ClientStream::Result& r);
  void onReply(std::int64_t t_received_ns);
  void sendPoll();
  void scheduleNextPoll();
  void armQuietTimer();
  void describeDevice();
  void fail(const std::string& what);

  Cs5Options options_;
  protocol::Cs5ClientStream stream_;
  asio::steady_timer poll_timer_, quiet_timer_;
  unsigned conn_ = 0;  // bumped at every connect and disconnect: stale timer handlers see another
  unsigned quiet_seq_ = 0;  // bumped at every quiet-timer arm: only the last wait counts
  std::atomic<std::uint64_t> polls_{0};
  bool stopping_ = false;
  Clock::duration poll_period_;
  Clock::time_point poll_origin_;
  std::uint64_t poll_tick_ = 0;
  std::optional<protocol::Cs5Layout> layout_;
  // Counter tracking, kept across reconnections.
  bool have_counter_ = false;
  std::uint32_t last_counter_ = 0;
  std::uint64_t last_seq_ = 0;
  // What the device description last said about the sweep.
  bool sweep_recording_ = false;
  std::uint32_t sweep_number_ = 0;
  std::atomic<double> rate_hz_{0.0};
  protocol::Cs5Snapshot snapshot_;  // scratch, source thread
  protocol::Frame frame_;           // scratch, source thread
};

std::unique_ptr<FrameSource> makeCs5Source(const Cs5Options& options);

}  // namespace emalive::drivers
