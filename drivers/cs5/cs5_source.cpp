#include "drivers/cs5/cs5_source.hpp"

#include "drivers/clock.hpp"
#include "protocol/format_error.hpp"

namespace emalive::drivers {

using protocol::Cs5ClientStream;

Cs5Source::Cs5Source(Cs5Options options)
    : TcpDeviceSource(options.net),
      options_(std::move(options)),
      poll_timer_(io()),
      quiet_timer_(io()),
      poll_period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / (options_.poll_hz > 0 ? options_.poll_hz : 1000.0)))) {
  if (poll_period_ <= Clock::duration::zero()) poll_period_ = Clock::duration(1);
  measureRateOnHostClock();
  rate_hz_ = options_.rate_hz > 0 ? options_.rate_hz : 0.0;
  SourceDevice d;
  d.has_sweep = true;
  d.nominal_rate_hz = rate_hz_;
  d.peer = peer();
  setDevice(std::move(d));
}

Cs5Source::~Cs5Source() { stop(); }

void Cs5Source::onConnected() {
  ++conn_;
  stream_.reset();
  layout_.reset();
  // Nothing to send: cs5recorder speaks first (`200 Welcome`).
}

void Cs5Source::onDisconnected() {
  ++conn_;
  poll_timer_.cancel();
  quiet_timer_.cancel();
  // A connection that ends in the middle of a reply (closed, or silent for silence_ms) lost it.
  if (!stopping_ && stream_.partial() > 0) addDecodeError();
  stream_.reset();
}

void Cs5Source::onBytes(const std::uint8_t* data, std::size_t n) {
  handle(stream_.feed(data, n));
  if (connected() && stream_.wantsQuietTimer()) armQuietTimer();
}

void Cs5Source::handle(const Cs5ClientStream::Result& r) {
  switch (r.kind) {
    case Cs5ClientStream::Result::Kind::NeedMore:
      return;
    case Cs5ClientStream::Result::Kind::GreetingDone:
      setStatus(SourceState::Connecting, "connected to " + peer() + " ('" + protocol::cs5Printable(r.text) +
                                             "'), asking for the reply layout");
      send("data\n");
      ++polls_;
      handle(stream_.beginProbe());
      return;
    case Cs5ClientStream::Result::Kind::Reply:
      onReply(steadyNowNs());
      return;
    case Cs5ClientStream::Result::Kind::GreetingRefused:
      // Not a reply we failed to decode: the device said no (or is not cs5recorder).
      dropConnection(peer() + ": " + r.text);
      return;
    case Cs5ClientStream::Result::Kind::Error:
      fail(r.text);
      return;
  }
}

void Cs5Source::fail(const std::string& what) {
  addDecodeError();
  dropConnection(peer() + ": " + what);
}

void Cs5Source::armQuietTimer() {
  const unsigned seq = ++quiet_seq_;
  quiet_timer_.expires_after(std::chrono::milliseconds(kCs5ProbeQuietMs));
  quiet_timer_.async_wait([this, c = conn_, seq](const asio::error_code& ec) {
    // A wait replaced by a later one may still run (it had fired already): only the last counts.
    if (ec || c != conn_ || seq != quiet_seq_ || stopping_) return;
    handle(stream_.quiet());
  });
}

void Cs5Source::onReply(std::int64_t t_received_ns) {
  quiet_timer_.cancel();
  ++quiet_seq_;
  if (!layout_) {
    layout_ = stream_.layout();
    if (!layout_) return fail("a reply without a layout");  // cannot happen: the stream sets it
    if (options_.rate_hz <= 0) rate_hz_ = protocol::cs5LayoutInfo(*layout_).nominal_rate_hz;
    poll_origin_ = Clock::now();
    poll_tick_ = 0;
    describeDevice();
  }
  const std::uint8_t* p = stream_.reply();
  const std::size_t size = stream_.replySize();
  // An all-zero reply is what the device answers before it has a sample: nothing to deliver.
  if (!protocol::isEmptyCs5Reply(p, size)) {
    try {
      protocol::decodeCs5Snapshot(p, size, *layout_, snapshot_);
    } catch (const protocol::FormatError& e) {
      return fail(e.what());
    }
    if (snapshot_.sweep_recording != sweep_recording_ || snapshot_.sweep_number != sweep_number_) {
      sweep_recording_ = snapshot_.sweep_recording;
      sweep_number_ = snapshot_.sweep_number;
      describeDevice();
    }
    const std::uint32_t c = snapshot_.counter;
    bool fresh = true;
    std::uint64_t seq = c;
    if (have_counter_) {
      // Steps modulo 2^31 (the counter's width): forward up to 2^30 is progress, else a restart.
      const std::uint32_t d = (c - last_counter_) & protocol::kCs5CounterMask;
      if (d == 0) {
        addRepeat();
        fresh = false;
      } else if (d < (1u << 30)) {
        seq = last_seq_ + d;
        if (d > 1) addGap(d - 1);
      } else {
        addCounterReset();
        seq = last_seq_ + 1;
      }
    }
    if (fresh) {
      have_counter_ = true;
      last_counter_ = c;
      last_seq_ = seq;
      protocol::cs5SnapshotToFrame(snapshot_,
                                   options_.use == Cs5Use::Positions ? protocol::Cs5Ag500Frames::Poses
                                                                     : protocol::Cs5Ag500Frames::Amplitudes,
                                   frame_);
      frame_.seq = seq;
      frame_.t_device_s = static_cast<double>(seq) / rate_hz_.load();
      frame_.t_received_ns = t_received_ns;
      deliver(frame_);
      noteFrame();
    }
  }
  if (connected() && !stopping_) scheduleNextPoll();
}

void Cs5Source::scheduleNextPoll() {
  ++poll_tick_;
  const Clock::time_point due = poll_origin_ + poll_period_ * static_cast<Clock::rep>(poll_tick_);
  const Clock::time_point now = Clock::now();
  if (due <= now) {
    // Late (a slow reply): skip the ticks that passed, poll at once.
    poll_tick_ = static_cast<std::uint64_t>((now - poll_origin_) / poll_period_);
    sendPoll();
    return;
  }
  poll_timer_.expires_at(due);
  poll_timer_.async_wait([this, c = conn_](const asio::error_code& ec) {
    if (ec || c != conn_ || stopping_) return;
    sendPoll();
  });
}

void Cs5Source::sendPoll() {
  if (!connected()) return;
  stream_.beginPoll();
  send("data\n");
  ++polls_;
}

void Cs5Source::describeDevice() {
  SourceDevice d;
  d.peer = peer();
  d.has_sweep = true;
  d.sweep_recording = sweep_recording_;
  d.sweep_number = sweep_number_;
  d.nominal_rate_hz = rate_hz_.load();
  if (layout_) {
    const protocol::Cs5LayoutInfo& l = protocol::cs5LayoutInfo(*layout_);
    d.model = l.model;
    d.layout = protocol::cs5LayoutDescription(*layout_);
    const bool amplitudes = *layout_ == protocol::Cs5Layout::Ag500 && options_.use == Cs5Use::Amplitudes;
    d.frames = protocol::toString(amplitudes ? protocol::FrameKind::Amplitudes : protocol::FrameKind::Poses);
    d.sensors = l.sensors;
    d.transmitters = l.transmitters;
  }
  setDevice(std::move(d));
}

std::unique_ptr<FrameSource> makeCs5Source(const Cs5Options& options) { return std::make_unique<Cs5Source>(options); }

}  // namespace emalive::drivers
