#pragma once
// Helpers of the cs5 tests: a source the test plays frame by frame (lock-step with the client,
// so no frame can be missed by timing), a tee that records what a real source played, a scripted
// raw TCP peer (a misbehaving cs5recorder) and a raw text client. Real loopback TCP; every wait
// has a timeout that only guards against hangs.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/cs5/cs5_source.hpp"
#include "drivers/frame_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/device/cs5_text.hpp"
#include "protocol/frame.hpp"

namespace emalive::test {

// A FrameSource whose frames the test delivers with play() (from the test's thread).
class StepSource : public drivers::FrameSource {
 public:
  explicit StepSource(double rate_hz = 200.0) : rate_hz_(rate_hz) {}
  void start(drivers::FrameSink& sink) override {
    std::lock_guard<std::mutex> lock(mutex_);
    sink_ = &sink;
  }
  void stop() override {
    std::lock_guard<std::mutex> lock(mutex_);
    sink_ = nullptr;
  }
  void play(const protocol::Frame& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sink_) sink_->onFrame(f);
  }
  drivers::SourceStatus status() const override { return {}; }
  drivers::SourceCounters counters() const override { return {}; }
  drivers::SourceDevice device() const override { return {}; }
  double rateHz() const override { return rate_hz_; }

 private:
  double rate_hz_;
  mutable std::mutex mutex_;
  drivers::FrameSink* sink_ = nullptr;
};

// Wraps a source and keeps a copy of every frame it delivers.
class TeeSource : public drivers::FrameSource, drivers::FrameSink {
 public:
  explicit TeeSource(std::unique_ptr<drivers::FrameSource> inner) : inner_(std::move(inner)) {}
  ~TeeSource() override { inner_->stop(); }
  void start(drivers::FrameSink& sink) override {
    sink_ = &sink;
    inner_->start(*this);
  }
  void stop() override { inner_->stop(); }
  drivers::SourceStatus status() const override { return inner_->status(); }
  drivers::SourceCounters counters() const override { return inner_->counters(); }
  drivers::SourceDevice device() const override { return inner_->device(); }
  double rateHz() const override { return inner_->rateHz(); }
  bool finished() const override { return inner_->finished(); }
  std::vector<protocol::Frame> played() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return played_;
  }

 private:
  void onFrame(const protocol::Frame& f) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      played_.push_back(f);
    }
    sink_->onFrame(f);
  }
  void onStatus(const drivers::SourceStatus& s) override { sink_->onStatus(s); }
  std::unique_ptr<drivers::FrameSource> inner_;
  drivers::FrameSink* sink_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<protocol::Frame> played_;
};

// Client options for a fake device on loopback: fast reconnects and a short reply timeout.
inline drivers::Cs5Options cs5ClientOptions(std::uint16_t port, drivers::Cs5Use use = drivers::Cs5Use::Amplitudes) {
  drivers::Cs5Options o;
  o.net.host = "127.0.0.1";
  o.net.port = port;
  o.net.connect_timeout_ms = 2000;
  o.net.stall_ms = 150;
  // The reply timeout: short enough that the tests of faults that end in it stay quick, long
  // enough that a poll delayed by a loaded machine (sanitizers, parallel tests) is not taken for
  // a dead device.
  o.net.silence_timeout_ms = std::getenv("EMALIVE_UNDER_SANITIZER") ? 4000 : 1500;
  o.net.max_backoff_ms = 100;
  o.poll_hz = 1000;
  o.use = use;
  return o;
}

// A blocking POSIX socket with poll() timeouts.
class RawSocket {
 public:
  RawSocket() = default;
  explicit RawSocket(int fd) : fd_(fd) {}
  RawSocket(RawSocket&& o) noexcept : fd_(o.fd_), in_(std::move(o.in_)) { o.fd_ = -1; }
  RawSocket& operator=(RawSocket&& o) noexcept {
    std::swap(fd_, o.fd_);
    std::swap(in_, o.in_);
    return *this;
  }
  ~RawSocket() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool valid() const { return fd_ >= 0; }

  static RawSocket connectTo(std::uint16_t port) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      throw std::runtime_error("connect to 127.0.0.1:" + std::to_string(port) + " failed");
    }
    int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return RawSocket(fd);
  }

  void send(const std::string& bytes) {
    std::size_t at = 0;
    while (at < bytes.size()) {
      ssize_t n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("send failed");
      at += static_cast<std::size_t>(n);
    }
  }

  // Reads what arrives within timeout into the internal buffer; false on EOF or timeout.
  bool fill(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char b[8192];
    ssize_t n = ::recv(fd_, b, sizeof b, 0);
    if (n <= 0) return false;
    in_.append(b, static_cast<std::size_t>(n));
    return true;
  }
  // Exactly n bytes (nullopt on EOF or after timeout).
  std::optional<std::string> readBytes(std::size_t n, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (in_.size() < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !fill(left)) return std::nullopt;
    }
    std::string out = in_.substr(0, n);
    in_.erase(0, n);
    return out;
  }
  // One line without its LF.
  std::optional<std::string> readLine(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const std::size_t lf = in_.find('\n');
      if (lf != std::string::npos) {
        std::string line = in_.substr(0, lf);
        in_.erase(0, lf + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !fill(left)) return std::nullopt;
    }
  }
  // The next complete text reply, parsed (with_payload: it ends with a `.` line).
  std::optional<protocol::Cs5Reply> readReply(bool with_payload,
                                              std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    protocol::Cs5ReplyParser parser;
    parser.expectReply(with_payload);
    std::vector<protocol::Cs5Reply> got;
    for (;;) {
      std::optional<std::string> line = readLine(timeout);
      if (!line) return std::nullopt;
      const std::string l = *line + "\n";
      parser.feed(reinterpret_cast<const std::uint8_t*>(l.data()), l.size(), got);
      if (!got.empty()) return got.front();
    }
  }
  // True when the peer closed (EOF) within timeout, with nothing more to read.
  bool closedByPeer(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char b[4096];
      ssize_t n = ::recv(fd_, b, sizeof b, 0);
      if (n == 0) return true;
      if (n < 0) return true;  // reset
      in_.append(b, static_cast<std::size_t>(n));
    }
    return false;
  }
  std::size_t buffered() const { return in_.size(); }

 private:
  int fd_ = -1;
  std::string in_;
};

// A listening socket on 127.0.0.1 (any port): a scripted cs5recorder.
class ScriptedPeer {
 public:
  ScriptedPeer() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 8) != 0)
      throw std::runtime_error("scripted peer: cannot listen");
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~ScriptedPeer() { ::close(fd_); }
  std::uint16_t port() const { return port_; }
  // The next client (invalid socket after timeout).
  RawSocket accept(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return RawSocket();
    return RawSocket(::accept(fd_, nullptr, nullptr));
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace emalive::test
