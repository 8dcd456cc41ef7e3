#include "drivers/net/tcp_device_source.hpp"

#include <asio/connect.hpp>
#include <asio/post.hpp>
#include <asio/write.hpp>
#include <chrono>
#include <exception>

#include "drivers/clock.hpp"

namespace emalive::drivers {

TcpDeviceSource::TcpDeviceSource(NetworkOptions options)
    : options_(std::move(options)),
      socket_(io_),
      resolver_(io_),
      connect_timer_(io_),
      reconnect_timer_(io_),
      watchdog_(io_),
      goodbye_timer_(io_) {}

TcpDeviceSource::~TcpDeviceSource() { stop(); }

void TcpDeviceSource::start(FrameSink& sink) {
  sink_ = &sink;
  thread_ = std::thread([this] { run(); });
}

void TcpDeviceSource::stop() {
  if (!thread_.joinable()) return;
  asio::post(io_, [this] { shutdown(); });
  thread_.join();
  setStatusQuiet(SourceState::Disconnected, "stopped");
}

void TcpDeviceSource::shutdown() {
  stopping_ = true;
  reconnect_timer_.cancel();
  if (connected_) {
    onStopping();
    if (!out_.empty()) {
      // Let the goodbye go out, but never wait long for a peer that does not read.
      goodbye_timer_.expires_after(std::chrono::milliseconds(200));
      goodbye_timer_.async_wait([this](const asio::error_code&) { closeSocket(); });
      return;
    }
  }
  closeSocket();
}

void TcpDeviceSource::run() {
  try {
    setStatus(SourceState::Connecting, "connecting to " + peer());
    asio::post(io_, [this] { connect(); });
    io_.run();
  } catch (const std::exception& e) {
    setStatus(SourceState::Error, e.what());
  } catch (...) {
    setStatus(SourceState::Error, "unknown exception in the network thread");
  }
}

void TcpDeviceSource::connect() {
  if (stopping_) return;
  const unsigned gen = ++generation_;
  connecting_ = true;
  connect_timer_.expires_after(std::chrono::milliseconds(options_.connect_timeout_ms));
  connect_timer_.async_wait([this, gen](const asio::error_code& ec) {
    if (ec || gen != generation_ || !connecting_) return;
    closeSocket();
    scheduleReconnect("connect " + peer() + ": no answer within " + std::to_string(options_.connect_timeout_ms) + " ms");
  });
  resolver_.async_resolve(options_.host, std::to_string(options_.port),
                          [this, gen](const asio::error_code& ec, asio::ip::tcp::resolver::results_type results) {
                            if (gen != generation_ || stopping_) return;
                            if (ec) {
                              closeSocket();
                              scheduleReconnect("resolve " + options_.host + ": " + ec.message());
                              return;
                            }
                            asio::async_connect(socket_, results,
                                                [this, gen](const asio::error_code& cec, const asio::ip::tcp::endpoint&) {
                                                  if (gen != generation_ || stopping_) return;
                                                  onConnect(cec);
                                                });
                          });
}

void TcpDeviceSource::onConnect(const asio::error_code& ec) {
  connect_timer_.cancel();
  connecting_ = false;
  if (ec) {
    closeSocket();
    scheduleReconnect("connect " + peer() + ": " + ec.message());
    return;
  }
  asio::error_code ignored;
  socket_.set_option(asio::ip::tcp::no_delay(true), ignored);
  connected_ = true;
  if (ever_connected_) addReconnect();
  ever_connected_ = true;
  backoff_ms_ = 100;
  last_byte_ns_ = last_frame_ns_ = steadyNowNs();
  resetRateMeter();
  setStatus(SourceState::Connecting, "connected to " + peer() + ", waiting for frames");
  const unsigned gen = generation_;
  onConnected();
  if (gen != generation_ || !connected_) return;  // the protocol gave up already
  startRead();
  startWatchdog();
}

void TcpDeviceSource::startRead() {
  const unsigned gen = generation_;
  socket_.async_read_some(asio::buffer(buf_), [this, gen](const asio::error_code& ec, std::size_t n) {
    if (gen != generation_ || stopping_) return;
    if (ec) {
      dropConnection(ec == asio::error::eof ? peer() + " closed the connection" : "read " + peer() + ": " + ec.message());
      return;
    }
    addBytes(n);
    last_byte_ns_ = steadyNowNs();
    onBytes(buf_.data(), n);
    if (gen == generation_ && connected_ && !stopping_) startRead();
  });
}

void TcpDeviceSource::send(std::string bytes) {
  if (!connected_) return;
  out_.push_back(std::move(bytes));
  if (!writing_) startWrite();
}

void TcpDeviceSource::startWrite() {
  writing_ = true;
  const unsigned gen = generation_;
  asio::async_write(socket_, asio::buffer(out_.front()), [this, gen](const asio::error_code& ec, std::size_t) {
    if (gen != generation_) return;
    writing_ = false;
    if (ec) {
      if (stopping_) return closeSocket();
      dropConnection("write " + peer() + ": " + ec.message());
      return;
    }
    out_.pop_front();
    if (!out_.empty()) return startWrite();
    if (stopping_) {
      goodbye_timer_.cancel();
      closeSocket();
    }
  });
}

void TcpDeviceSource::noteFrame() { last_frame_ns_ = steadyNowNs(); }

void TcpDeviceSource::dropConnection(const std::string& reason) {
  if (!connected_ && !connecting_) return;
  closeSocket();
  scheduleReconnect(reason);
}

void TcpDeviceSource::closeSocket() {
  const bool was_up = connected_;
  ++generation_;
  connected_ = false;
  connecting_ = false;
  writing_ = false;
  out_.clear();
  asio::error_code ignored;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
  resolver_.cancel();
  connect_timer_.cancel();
  watchdog_.cancel();
  if (was_up) onDisconnected();
}

void TcpDeviceSource::scheduleReconnect(const std::string& reason) {
  if (stopping_) return;
  setStatus(SourceState::Disconnected, reason);
  reconnect_timer_.expires_after(std::chrono::milliseconds(backoff_ms_));
  backoff_ms_ = std::min(backoff_ms_ * 2, options_.max_backoff_ms);
  reconnect_timer_.async_wait([this](const asio::error_code& ec) {
    if (!ec) connect();
  });
}

void TcpDeviceSource::startWatchdog() {
  const int period_ms = std::max(1, std::min(options_.stall_ms, options_.silence_timeout_ms) / 4);
  const unsigned gen = generation_;
  watchdog_.expires_after(std::chrono::milliseconds(period_ms));
  watchdog_.async_wait([this, gen](const asio::error_code& ec) {
    if (ec || gen != generation_ || stopping_ || !connected_) return;
    const std::int64_t now = steadyNowNs();
    if (now - last_byte_ns_ >= std::int64_t(options_.silence_timeout_ms) * 1'000'000) {
      dropConnection("no data from " + peer() + " for " + std::to_string(options_.silence_timeout_ms) + " ms");
      return;
    }
    if (now - last_frame_ns_ >= std::int64_t(options_.stall_ms) * 1'000'000 && status().state == SourceState::Streaming)
      setStatus(SourceState::Stalled, "no frame for " + std::to_string(options_.stall_ms) + " ms");
    startWatchdog();
  });
}

}  // namespace emalive::drivers
