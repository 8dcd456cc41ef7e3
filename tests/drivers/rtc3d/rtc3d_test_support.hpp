#pragma once
// Helpers of the RTC3D tests: a synthetic pose source with known values, a source wrapper that
// starts its source only when the test says (so that a client is streaming from the very first
// frame), and raw blocking TCP peers (a client that sends commands and reads packets, a
// scripted server) with poll timeouts that only guard against hangs.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "drivers/frame_source.hpp"
#include "drivers/paced_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/device/rtc3d_packet.hpp"
#include "protocol/pose_angles.hpp"

namespace emalive::test {

namespace rtc3d = protocol::rtc3d;

// Pose frames with values that identify them: sensor i of frame seq at x = seq / 4 + i, ...;
// sensor 2 is invalid on every 7th frame; even sensors carry a full rotation, odd ones phi/theta
// only (a 5-DOF coil).
inline protocol::Frame scriptedPoseFrame(std::uint64_t seq, int sensors, double rate_hz) {
  protocol::Frame f = protocol::Frame::posesFrame(sensors);
  f.seq = seq;
  f.t_device_s = static_cast<double>(seq) / rate_hz;
  f.valid_mask = protocol::lowBits(sensors);
  for (int i = 0; i < sensors; ++i) {
    protocol::DevicePose& p = f.poses[static_cast<std::size_t>(i)];
    const double s = static_cast<double>(seq % 100000);
    p.record = {static_cast<float>(s / 4 + i), static_cast<float>(-s / 8 - 2 * i), static_cast<float>(10 + 0.01 * s + i),
                static_cast<float>(-170 + std::fmod(s * 1.3 + 25 * i, 340)), static_cast<float>(-80 + std::fmod(s * 0.7 + 10 * i, 160)),
                static_cast<float>(0.001 * i), 0.0f};
    if (i % 2 == 0) {
      const double a = 0.01 * s + i;
      const double n = std::sqrt(1 + 0.25 + 0.09);
      p.q_wxyz = {static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a) * 1 / n), static_cast<float>(std::sin(a) * 0.5 / n),
                  static_cast<float>(std::sin(a) * 0.3 / n)};
      p.has_rotation = true;
    }
  }
  if (sensors > 2 && seq % 7 == 0) {
    f.valid_mask &= ~(1u << 2);
    f.poses[2].record.x_mm = std::numeric_limits<float>::quiet_NaN();
  }
  return f;
}

// A finite paced source of scriptedPoseFrame()s: frames 0 .. count-1 at rate x speed. With
// holdFrom(n), frame n and later wait until allowUpTo() lets them go (a test lets the client
// reconnect before the rest is played).
class ScriptedPoseSource : public drivers::PacedSource {
 public:
  ScriptedPoseSource(int sensors, double rate_hz, double speed, std::uint64_t count,
                     std::vector<std::string> labels = {})
      : PacedSource(rate_hz, speed, nullptr), sensors_(sensors), rate_hz_(rate_hz), count_(count), limit_(count) {
    drivers::SourceDevice d;
    d.model = "script";
    d.sensors = sensors;
    d.frames = "poses";
    d.nominal_rate_hz = rate_hz;
    d.labels = std::move(labels);
    setDevice(std::move(d));
  }
  ~ScriptedPoseSource() override { stop(); }
  // Before start: frames from n on wait for allowUpTo().
  void holdFrom(std::uint64_t n) { limit_ = n; }
  void allowUpTo(std::uint64_t n) {
    {
      std::lock_guard<std::mutex> lock(gate_mutex_);
      limit_ = n;
    }
    gate_cv_.notify_all();
  }
  void stop() override {
    {
      std::lock_guard<std::mutex> lock(gate_mutex_);
      stopping_ = true;
    }
    gate_cv_.notify_all();
    PacedSource::stop();
  }

 protected:
  bool produce(protocol::Frame& frame) override {
    if (next_ >= count_) return false;
    {
      std::unique_lock<std::mutex> lock(gate_mutex_);
      gate_cv_.wait(lock, [&] { return stopping_ || next_ < limit_; });
      if (stopping_) return false;
    }
    frame = scriptedPoseFrame(next_++, sensors_, rate_hz_);
    return true;
  }

 private:
  int sensors_;
  double rate_hz_;
  std::uint64_t count_;
  std::uint64_t next_ = 0;
  std::mutex gate_mutex_;
  std::condition_variable gate_cv_;
  std::uint64_t limit_;
  bool stopping_ = false;
};

// Holds a source back until release(): the fake device then plays it from its first frame to a
// client that is already streaming.
class DeferredSource : public drivers::FrameSource {
 public:
  explicit DeferredSource(std::unique_ptr<drivers::FrameSource> inner) : inner_(std::move(inner)) {}
  ~DeferredSource() override { stop(); }
  void start(drivers::FrameSink& sink) override {
    std::lock_guard<std::mutex> lock(mutex_);
    sink_ = &sink;
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sink_ && !started_) {
      started_ = true;
      inner_->start(*sink_);
    }
  }
  void stop() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (started_) inner_->stop();
  }
  drivers::SourceStatus status() const override { return inner_->status(); }
  drivers::SourceCounters counters() const override { return inner_->counters(); }
  double rateHz() const override { return inner_->rateHz(); }
  bool finished() const override { return inner_->finished(); }
  drivers::SourceDevice device() const override { return inner_->device(); }

 private:
  std::unique_ptr<drivers::FrameSource> inner_;
  std::mutex mutex_;
  drivers::FrameSink* sink_ = nullptr;
  bool started_ = false;
};

// Client options for loopback tests: short timeouts so that faults resolve quickly.
inline drivers::Rtc3dOptions loopbackOptions(std::uint16_t port, double frequency_hz = 0) {
  drivers::Rtc3dOptions o;
  o.net.host = "127.0.0.1";
  o.net.port = port;
  o.net.connect_timeout_ms = 1000;
  o.net.stall_ms = 150;
  o.net.silence_timeout_ms = 2000;
  o.net.max_backoff_ms = 100;
  o.frequency_hz = frequency_hz;
  return o;
}

// ---- raw blocking sockets ----

// Reads exactly n bytes within the timeout; false on timeout, EOF or error.
inline bool readExactly(int fd, std::uint8_t* out, std::size_t n, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::size_t got = 0;
  while (got < n) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    const ssize_t r = ::recv(fd, out + got, n - got, 0);
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

inline void writeAll(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w <= 0) return;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}
inline void writeAll(int fd, const rtc3d::Bytes& b) { writeAll(fd, b.data(), b.size()); }

struct RawPacket {
  std::uint32_t type = 0;
  rtc3d::Bytes payload;
  std::string text() const { return rtc3d::packetText(payload.data(), payload.size()); }
};

// One packet (header always big-endian); nullopt on timeout or a closed connection.
inline std::optional<RawPacket> readPacket(int fd, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  std::uint8_t h[8];
  if (!readExactly(fd, h, 8, timeout)) return std::nullopt;
  RawPacket p;
  const std::uint32_t size = rtc3d::loadU32(h, rtc3d::ByteOrder::BigEndian);
  p.type = rtc3d::loadU32(h + 4, rtc3d::ByteOrder::BigEndian);
  if (size < 8 || size > 1'000'000) return std::nullopt;
  p.payload.resize(size - 8);
  if (!readExactly(fd, p.payload.data(), p.payload.size(), timeout)) return std::nullopt;
  return p;
}

// True once the peer has closed (EOF) within the timeout; bytes before it are discarded.
inline bool waitForClose(int fd, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::uint8_t b[4096];
  while (std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t r = ::recv(fd, b, sizeof b, 0);
    if (r <= 0) return true;
  }
  return false;
}

// A blocking TCP client of the fake device.
class RawClient {
 public:
  explicit RawClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect failed");
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~RawClient() { ::close(fd_); }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;
  void command(const std::string& text) { writeAll(fd_, rtc3d::encodeTextPacket(rtc3d::PacketType::Command, text)); }
  std::optional<RawPacket> read(std::chrono::milliseconds timeout = std::chrono::seconds(10)) { return readPacket(fd_, timeout); }
  // The next packet of this type, skipping others (data frames between replies).
  std::optional<RawPacket> readType(rtc3d::PacketType type, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    for (;;) {
      std::optional<RawPacket> p = read(timeout);
      if (!p || p->type == static_cast<std::uint32_t>(type)) return p;
    }
  }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// A TCP server on a loopback port that runs `script` on each accepted connection, one at a
// time, in its own thread, until destroyed. The script gets the connected socket.
class ScriptedServer {
 public:
  using Script = std::function<void(int fd, int connection)>;
  explicit ScriptedServer(Script script) : script_(std::move(script)) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 4) != 0)
      throw std::runtime_error("listen failed");
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~ScriptedServer() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  std::uint16_t port() const { return port_; }
  bool stopping() const { return stop_; }
  int connections() const { return connections_; }

 private:
  void run() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) continue;
      const int n = ++connections_;
      script_(fd, n);
      ::close(fd);
    }
  }
  Script script_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  std::thread thread_;
};

}  // namespace emalive::test
