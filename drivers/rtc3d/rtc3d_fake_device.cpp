#include "drivers/rtc3d/rtc3d_fake_device.hpp"

#include <asio/executor_work_guard.hpp>
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/post.hpp>
#include <asio/steady_timer.hpp>
#include <asio/write.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <list>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include "protocol/device/rtc3d_command.hpp"
#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_packet.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "protocol/device/rtc3d_poses.hpp"
#include "protocol/device/rtc3d_xml.hpp"
#include "protocol/format_error.hpp"

namespace emalive::drivers {

namespace rtc3d = protocol::rtc3d;
using asio::ip::tcp;

namespace {

constexpr std::size_t kMaxQueuedBytes = 8u << 20;  // a client this far behind is not reading: closed
constexpr std::uint32_t kOversizedPacketSize = rtc3d::kMaxPacketSize + 1;

// A played frame ready for sending: poses and which of them are usable.
struct Played {
  protocol::Frame frame;
  std::uint32_t usable = 0;
};

// One frame as it goes out, with the faults decided when it was played.
struct Outgoing {
  std::shared_ptr<const Played> played;
  std::uint32_t frame_number = 0;
  std::uint64_t timestamp_us = 0;
  std::uint32_t forced_missing = 0;  // tools sent all 0xFF by the missing-tool fault
  bool truncate = false, oversize = false, wrong_size = false;
};

std::uint64_t periodFrames(double every_s, double rate_hz) {
  if (every_s <= 0) return 0;
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every_s * rate_hz)));
}

}  // namespace

struct Rtc3dFakeDevice::Impl {
  struct Client {
    explicit Client(asio::io_context& io) : socket(io) {}
    tcp::socket socket;
    std::array<std::uint8_t, 4096> rbuf{};
    rtc3d::PacketSplitter splitter;
    rtc3d::ByteOrder order = rtc3d::ByteOrder::BigEndian;
    bool streaming = false;
    std::uint64_t divisor = 1;
    std::uint64_t stream_counter = 0;
    std::uint64_t frames_sent = 0;
    std::deque<std::shared_ptr<const rtc3d::Bytes>> out;
    std::size_t out_bytes = 0;
    bool writing = false;
    bool close_after_flush = false;
    bool closed = false;
  };
  using ClientPtr = std::shared_ptr<Client>;

  // Takes the played source's frames on its thread and hands them to the network thread.
  struct Sink : FrameSink {
    explicit Sink(Impl& i) : impl(i) {}
    void onFrame(const protocol::Frame& f) override { impl.onSourceFrame(f); }
    void onStatus(const SourceStatus&) override {}
    Impl& impl;
  };

  Impl(std::unique_ptr<FrameSource> src, FakeDeviceOptions opts)
      : source(std::move(src)), options(std::move(opts)), acceptor(io), stall_timer(io), sink(*this),
        rng(options.faults.seed) {
    const double rate = source->rateHz() > 0 ? source->rateHz() : protocol::kAg500RateHz;
    rate_hz = rate;
    const FakeDeviceFaults& f = options.faults;
    drop_period = periodFrames(f.drop_connection_every_s, rate);
    stall_period = f.stall_ms > 0 ? periodFrames(f.stall_every_s, rate) : 0;
    truncate_period = periodFrames(f.truncate_every_s, rate);
    oversize_period = periodFrames(f.oversize_every_s, rate);
    wrong_size_period = periodFrames(f.wrong_size_every_s, rate);
    jump_period = f.counter_jump > 0 ? periodFrames(f.counter_jump_every_s, rate) : 0;
    const std::string where = options.listen_address + ":" + std::to_string(options.port);
    try {
      const tcp::endpoint ep(asio::ip::make_address(options.listen_address), options.port);
      acceptor.open(ep.protocol());
      acceptor.set_option(tcp::acceptor::reuse_address(true));
      acceptor.bind(ep);
      acceptor.listen();
      bound_port = acceptor.local_endpoint().port();
    } catch (const std::system_error& e) {
      throw std::runtime_error("fake-device rtc3d: cannot listen on " + where + ": " + e.code().message());
    }
  }

  // ---- source thread ----
  void onSourceFrame(const protocol::Frame& f) {
    auto p = std::make_shared<Played>();
    p->frame = f;
    if (f.kind == protocol::FrameKind::Amplitudes) {
      // The Wave reports poses: solve AG500 amplitudes when the program gave us a solver.
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (auto& pose : p->frame.poses) {
        pose.record = {nan, nan, nan, nan, nan, nan, nan};
        pose.has_rotation = false;
      }
      if (options.solve_poses) options.solve_poses(p->frame);
      for (int i = 0; i < p->frame.sensors && i < protocol::kMaxSensors; ++i) {
        const protocol::PosRecord& r = p->frame.poses[static_cast<std::size_t>(i)].record;
        if (std::isfinite(r.x_mm) && std::isfinite(r.y_mm) && std::isfinite(r.z_mm) && std::isfinite(r.phi_deg) &&
            std::isfinite(r.theta_deg))
          p->usable |= 1u << i;
      }
    } else {
      p->usable = f.valid_mask & protocol::lowBits(f.sensors);
    }
    asio::post(io, [this, p] { onPlayed(p); });
  }

  // ---- network thread ----
  static bool eligible(const Client& c) { return c.streaming && !c.closed && !c.close_after_flush && c.frames_sent > 0; }

  bool anyEligible() const {
    for (const auto& c : clients)
      if (eligible(*c)) return true;
    return false;
  }

  void onPlayed(const std::shared_ptr<const Played>& p) {
    if (stopping) return;
    std::uint64_t k;
    {
      std::lock_guard<std::mutex> lock(mutex);
      k = ++st.frames_played;
    }
    const FakeDeviceFaults& f = options.faults;
    const bool any = anyEligible();
    if (jump_period && k % jump_period == 0) {
      jump_offset += static_cast<std::uint32_t>(f.counter_jump);
      if (any) {
        std::lock_guard<std::mutex> lock(mutex);
        ++st.counter_jumps;
        st.frames_skipped_by_jumps += static_cast<std::uint64_t>(f.counter_jump);
      }
    }
    Outgoing o;
    o.played = p;
    o.frame_number = static_cast<std::uint32_t>(p->frame.seq + jump_offset);
    o.timestamp_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, p->frame.t_device_s) * 1e6));
    if (f.missing_tool_p > 0) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int i = 0; i < p->frame.sensors && i < protocol::kMaxSensors; ++i)
        if (u(rng) < f.missing_tool_p) o.forced_missing |= 1u << i;
    }
    o.truncate = truncate_period && k % truncate_period == 0;
    o.oversize = oversize_period && k % oversize_period == 0;
    o.wrong_size = wrong_size_period && k % wrong_size_period == 0;
    latest = o;
    if (drop_period && k % drop_period == 0) {
      const std::list<ClientPtr> all = clients;  // closeClient() removes from `clients`
      for (const auto& c : all)
        if (eligible(*c)) {
          {
            std::lock_guard<std::mutex> lock(mutex);
            ++st.dropped_connections;
          }
          // Like a server that closes its socket: what it already sent still arrives (the
          // frames counted as sent are exactly the ones the client can receive).
          c->close_after_flush = true;
          if (!c->writing) closeClient(c);
        }
    }
    if (!stalled && stall_period && k % stall_period == 0 && any) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++st.stalls;
      }
      stalled = true;
      stall_timer.expires_after(std::chrono::milliseconds(f.stall_ms));
      stall_timer.async_wait([this](const asio::error_code& ec) {
        if (ec || stopping) return;
        stalled = false;
        std::deque<Outgoing> due;
        due.swap(held);
        for (const Outgoing& h : due) dispatch(h);
      });
    }
    if (stalled) {
      held.push_back(std::move(o));
      return;
    }
    dispatch(o);
  }

  rtc3d::Bytes encodeFor(const Client& c, const Outgoing& o, std::uint32_t& missing_made) const {
    const protocol::Frame& fr = o.played->frame;
    rtc3d::DataFrame df;
    rtc3d::Component comp;
    comp.type = static_cast<std::uint32_t>(rtc3d::ComponentType::Tool6d);
    comp.frame_number = o.frame_number;
    comp.timestamp_us = o.timestamp_us;
    missing_made = 0;
    for (int i = 0; i < fr.sensors && i < protocol::kMaxSensors; ++i) {
      const bool usable = (o.played->usable >> i) & 1u;
      if ((o.forced_missing >> i) & 1u) {
        comp.tools.push_back(rtc3d::Tool6d::missing());
        ++missing_made;
      } else {
        comp.tools.push_back(rtc3d::toolFromPose(fr.poses[static_cast<std::size_t>(i)], usable));
      }
    }
    df.components.push_back(std::move(comp));
    return rtc3d::encodeDataFramePacket(df, c.order);
  }

  void dispatch(const Outgoing& o) {
    const std::list<ClientPtr> all = clients;  // a client may be closed on the way
    for (const auto& c : all) {
      if (!c->streaming || c->closed || c->close_after_flush) continue;
      if (c->stream_counter++ % c->divisor != 0) continue;
      const bool can_see = c->frames_sent > 0;
      std::uint32_t missing_made = 0;
      rtc3d::Bytes pkt = encodeFor(*c, o, missing_made);
      if (can_see && o.wrong_size && o.played->frame.sensors > 0) {
        // The component's size field (packet offset 8 + 4) 32 bytes short of its items.
        const std::uint32_t csize = rtc3d::loadU32(pkt.data() + 12, c->order);
        rtc3d::storeU32(pkt, 12, csize - static_cast<std::uint32_t>(rtc3d::kTool6dSize), c->order);
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++st.wrong_sized;
        }
        queue(c, std::move(pkt));
      } else if (can_see && o.oversize) {
        pkt.resize(kOversizedPacketSize, 0);
        rtc3d::storeU32(pkt, 0, kOversizedPacketSize, rtc3d::ByteOrder::BigEndian);
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++st.oversized;
        }
        queue(c, std::move(pkt));
      } else if (can_see && o.truncate) {
        pkt.resize(pkt.size() / 2);
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++st.truncated;
        }
        queue(c, std::move(pkt));
        c->close_after_flush = true;
        if (!c->writing) closeClient(c);
      } else {
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++st.frames_sent;
          st.missing_items += missing_made;
        }
        ++c->frames_sent;
        queue(c, std::move(pkt));
      }
    }
  }

  void queue(const ClientPtr& c, rtc3d::Bytes bytes) {
    if (c->closed) return;
    c->out_bytes += bytes.size();
    c->out.push_back(std::make_shared<const rtc3d::Bytes>(std::move(bytes)));
    if (c->out_bytes > kMaxQueuedBytes) return closeClient(c);
    if (!c->writing) startWrite(c);
  }

  void startWrite(const ClientPtr& c) {
    if (c->closed || c->out.empty()) return;
    c->writing = true;
    const std::shared_ptr<const rtc3d::Bytes> b = c->out.front();
    asio::async_write(c->socket, asio::buffer(*b), [this, c, b](const asio::error_code& ec, std::size_t) {
      c->writing = false;
      if (c->closed) return;
      if (ec) return closeClient(c);
      c->out_bytes -= b->size();
      c->out.pop_front();
      if (!c->out.empty()) return startWrite(c);
      if (c->close_after_flush) closeClient(c);
    });
  }

  void sendText(const ClientPtr& c, rtc3d::PacketType type, const std::string& text) {
    queue(c, rtc3d::encodeTextPacket(type, text));
  }

  void closeClient(const ClientPtr& c) {
    if (c->closed) return;
    c->closed = true;
    c->streaming = false;
    asio::error_code ignored;
    c->socket.shutdown(tcp::socket::shutdown_both, ignored);
    c->socket.close(ignored);
    clients.remove(c);
    client_count = static_cast<int>(clients.size());
  }

  void accept() {
    auto c = std::make_shared<Client>(io);
    acceptor.async_accept(c->socket, [this, c](const asio::error_code& ec) {
      if (stopping) return;
      if (!ec) {
        asio::error_code ignored;
        c->socket.set_option(tcp::no_delay(true), ignored);
        clients.push_back(c);
        client_count = static_cast<int>(clients.size());
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++st.connections;
        }
        startRead(c);
      }
      accept();
    });
  }

  void startRead(const ClientPtr& c) {
    c->socket.async_read_some(asio::buffer(c->rbuf), [this, c](const asio::error_code& ec, std::size_t n) {
      if (c->closed || stopping) return;
      if (ec) return closeClient(c);
      try {
        c->splitter.feed(c->rbuf.data(), n, [this, c](const rtc3d::PacketView& p) { onPacket(c, p); });
      } catch (const protocol::FormatError& e) {
        sendText(c, rtc3d::PacketType::Error, std::string("Error-") + e.what());
        c->close_after_flush = true;
        if (!c->writing) closeClient(c);
        return;
      }
      if (!c->closed) startRead(c);
    });
  }

  void onPacket(const ClientPtr& c, const rtc3d::PacketView& p) {
    if (c->closed || c->close_after_flush) return;
    if (p.type != static_cast<std::uint32_t>(rtc3d::PacketType::Command)) {
      sendText(c, rtc3d::PacketType::Error,
               "Error-Wrong packet type: expected a command (type 1), got " + rtc3d::packetTypeName(p.type));
      return;
    }
    const std::string text = rtc3d::packetText(p);
    onCommand(c, text);
    // Recorded once it has taken effect: a test that waits for a command sees its effect.
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++st.commands;
      commands.push_back(text);
    }
    commands_cv.notify_all();
  }

  std::vector<std::string> labels() const {
    std::vector<std::string> l = options.labels;
    const SourceDevice d = source->device();
    if (l.empty()) l = d.labels;
    int n = d.sensors;
    if (n <= 0 && latest) n = latest->played->frame.sensors;
    if (n <= 0) n = static_cast<int>(l.size());
    l.resize(static_cast<std::size_t>(std::max(0, n)));
    for (std::size_t i = 0; i < l.size(); ++i)
      if (l[i].empty()) l[i] = "Sensor" + std::to_string(i + 1);
    return l;
  }

  void onCommand(const ClientPtr& c, const std::string& text) {
    const rtc3d::Command cmd = rtc3d::parseCommand(text);
    if (cmd.is("version")) return;
    if (cmd.is("setbyteorder")) {
      const std::optional<rtc3d::ByteOrder> o = rtc3d::parseByteOrder(cmd);
      if (!o) return sendText(c, rtc3d::PacketType::Error, "Error-SetByteOrder needs BigEndian or LittleEndian: " + text);
      c->order = *o;
      return;
    }
    if (cmd.is("sendparameters")) {
      rtc3d::Parameters p;
      p.server_name = "emalive fake-device (NDI Wave RTC3D)";
      p.server_version = "1.0";
      p.port = bound_port;
      if (source->rateHz() > 0) p.frequency_hz = source->rateHz();
      p.tool_labels = labels();
      return sendText(c, rtc3d::PacketType::Xml, rtc3d::makeParametersXml(p));
    }
    if (cmd.is("streamframes")) {
      const rtc3d::StreamRequest r = rtc3d::parseStreamFrames(cmd);
      if (!r.error.empty()) return sendText(c, rtc3d::PacketType::Error, "Error-StreamFrames: " + r.error);
      if (r.mode == rtc3d::StreamMode::Stop) {
        c->streaming = false;
        return;
      }
      if (!r.wants_6d) return sendText(c, rtc3d::PacketType::Error, "Error-StreamFrames: this device streams 6D only");
      c->divisor = 1;
      if (r.mode == rtc3d::StreamMode::FrequencyDivisor) c->divisor = static_cast<std::uint64_t>(r.value);
      if (r.mode == rtc3d::StreamMode::Frequency)
        c->divisor = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(rate_hz / r.value)));
      c->stream_counter = 0;
      c->streaming = true;
      if (options.start_with_first_client) startSource();
      return;
    }
    if (cmd.is("sendcurrentframe")) {
      if (!latest) return queue(c, rtc3d::encodeEmptyPacket(rtc3d::PacketType::NoData));
      std::uint32_t missing_made = 0;
      return queue(c, encodeFor(*c, *latest, missing_made));
    }
    if (cmd.is("bye")) {
      c->streaming = false;
      sendText(c, rtc3d::PacketType::Command, "Bye");
      c->close_after_flush = true;
      if (!c->writing) closeClient(c);
      return;
    }
    if (cmd.name.empty()) return sendText(c, rtc3d::PacketType::Error, "Error-Empty command");
    sendText(c, rtc3d::PacketType::Error, "Error-Unknown command: " + text);
  }

  // Starts the played source once (start(), or the first StreamFrames with
  // start_with_first_client); never after stop() began.
  void startSource() {
    std::lock_guard<std::mutex> lock(source_mutex);
    if (source_started || source_stopping) return;
    source_started = true;
    source->start(sink);
  }

  // Stops the played source (no frame after this returns) and keeps it from starting.
  void stopSource() {
    {
      std::lock_guard<std::mutex> lock(source_mutex);
      source_stopping = true;
      if (!source_started) return;
    }
    source->stop();
  }

  void shutdownOnNetworkThread() {
    stopping = true;
    asio::error_code ignored;
    acceptor.close(ignored);
    stall_timer.cancel();
    const std::list<ClientPtr> all = clients;
    for (const auto& c : all) closeClient(c);
  }

  std::unique_ptr<FrameSource> source;
  FakeDeviceOptions options;
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer stall_timer;
  Sink sink;
  std::thread thread;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::uint16_t bound_port = 0;
  bool started = false, stopped = false;
  double rate_hz = 0;
  std::uint64_t drop_period = 0, stall_period = 0, truncate_period = 0, oversize_period = 0, wrong_size_period = 0,
                jump_period = 0;

  // Network thread only:
  std::list<ClientPtr> clients;
  bool stopping = false;
  bool stalled = false;
  std::deque<Outgoing> held;
  std::optional<Outgoing> latest;
  std::uint32_t jump_offset = 0;
  std::mt19937_64 rng;

  // Any thread:
  std::mutex source_mutex;  // guards the two flags below and starting the source
  bool source_started = false, source_stopping = false;
  std::atomic<int> client_count{0};
  mutable std::mutex mutex;  // guards st, commands
  mutable std::condition_variable commands_cv;
  FakeDeviceStats st;
  std::vector<std::string> commands;
};

Rtc3dFakeDevice::Rtc3dFakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options)
    : impl_(std::make_unique<Impl>(std::move(source), std::move(options))) {}

Rtc3dFakeDevice::~Rtc3dFakeDevice() { stop(); }

std::uint16_t Rtc3dFakeDevice::port() const { return impl_->bound_port; }

void Rtc3dFakeDevice::start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->work.emplace(asio::make_work_guard(impl_->io));
  impl_->accept();
  impl_->thread = std::thread([this] {
    // Nothing escapes the network thread: a handler's exception ends the serving.
    try {
      impl_->io.run();
    } catch (...) {
    }
  });
  if (!impl_->options.start_with_first_client) impl_->startSource();
}

void Rtc3dFakeDevice::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  if (!impl_->started) return;
  impl_->stopSource();  // no frame after this
  asio::post(impl_->io, [this] { impl_->shutdownOnNetworkThread(); });
  impl_->work.reset();
  impl_->thread.join();
}

FakeDeviceStats Rtc3dFakeDevice::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->st;
}

bool Rtc3dFakeDevice::finished() const { return impl_->source->finished(); }

std::vector<std::string> Rtc3dFakeDevice::commandsReceived() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->commands;
}

bool Rtc3dFakeDevice::waitForCommand(std::string_view name, std::chrono::milliseconds timeout, std::size_t count) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->commands_cv.wait_for(lock, timeout, [&] {
    std::size_t n = 0;
    for (const std::string& c : impl_->commands) n += rtc3d::equalsIgnoreCase(rtc3d::parseCommand(c).name, name);
    return n >= count;
  });
}

int Rtc3dFakeDevice::clientCount() const { return impl_->client_count.load(); }

std::unique_ptr<FakeDeviceServer> makeRtc3dFakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options) {
  return std::make_unique<Rtc3dFakeDevice>(std::move(source), std::move(options));
}

}  // namespace emalive::drivers
