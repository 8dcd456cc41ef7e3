#include "drivers/serial/serial_source.hpp"

#include <asio/post.hpp>
#include <chrono>
#include <exception>

#include "drivers/clock.hpp"

namespace emalive::drivers {

SerialSource::SerialSource(const SerialOptions& options)
    : options_(options), port_(io_), reopen_timer_(io_), watchdog_(io_) {
  setDevice(ag500LinkDevice("AG500 (device link over serial)", options.device));
}

SerialSource::~SerialSource() { stop(); }

void SerialSource::start(FrameSink& sink) {
  sink_ = &sink;
  thread_ = std::thread([this] { run(); });
}

void SerialSource::stop() {
  if (!thread_.joinable()) return;
  asio::post(io_, [this] {
    stopping_ = true;
    asio::error_code ec;
    reopen_timer_.cancel();
    watchdog_.cancel();
    port_.close(ec);
  });
  thread_.join();
  setStatusQuiet(SourceState::Disconnected, "stopped");
}

void SerialSource::run() {
  try {
    setStatus(SourceState::Connecting);
    asio::post(io_, [this] { tryOpen(); });
    io_.run();
  } catch (const std::exception& e) {
    setStatus(SourceState::Error, e.what());
  } catch (...) {
    setStatus(SourceState::Error, "unknown exception in the serial thread");
  }
}

void SerialSource::tryOpen() {
  if (stopping_) return;
  asio::error_code ec;
  port_.open(options_.device, ec);
  if (!ec) {
    using SP = asio::serial_port_base;
    port_.set_option(SP::baud_rate(options_.baud), ec);
    if (!ec) port_.set_option(SP::character_size(8), ec);
    if (!ec) port_.set_option(SP::parity(SP::parity::none), ec);
    if (!ec) port_.set_option(SP::stop_bits(SP::stop_bits::one), ec);
    if (!ec) {
      SP::flow_control::type flow = options_.flow == FlowControl::Hardware ? SP::flow_control::hardware
                                    : options_.flow == FlowControl::Software ? SP::flow_control::software
                                                                             : SP::flow_control::none;
      port_.set_option(SP::flow_control(flow), ec);
    }
    if (ec) {
      asio::error_code ignored;
      port_.close(ignored);
      scheduleReopen("configure " + options_.device + ": " + ec.message());
      return;
    }
  } else {
    scheduleReopen("open " + options_.device + ": " + ec.message());
    return;
  }
  if (ever_opened_) addReconnect();
  ever_opened_ = true;
  backoff_ms_ = 100;
  decoder_.discardBuffered();  // a partial frame from before cannot continue
  takeLinkCounters(decoder_.counters());
  last_frame_ns_ = steadyNowNs();
  setStatus(SourceState::Connecting, "port open, waiting for frames");
  startRead();
  startWatchdog();
}

void SerialSource::scheduleReopen(const std::string& reason) {
  if (stopping_) return;
  setStatus(SourceState::Disconnected, reason);
  watchdog_.cancel();
  reopen_timer_.expires_after(std::chrono::milliseconds(backoff_ms_));
  backoff_ms_ = std::min(backoff_ms_ * 2, options_.max_backoff_ms);
  reopen_timer_.async_wait([this](const asio::error_code& ec) {
    if (!ec) tryOpen();
  });
}

void SerialSource::startRead() {
  port_.async_read_some(asio::buffer(buf_), [this](const asio::error_code& ec, std::size_t n) {
    if (stopping_) return;
    if (ec) {
      asio::error_code ignored;
      port_.close(ignored);
      scheduleReopen("read " + options_.device + ": " + ec.message());
      return;
    }
    std::int64_t now = steadyNowNs();
    addBytes(n);
    bool got = false;
    decoder_.feed(buf_.data(), n, now, [&](const protocol::Frame& f) {
      got = true;
      takeLinkCounters(decoder_.counters());
      deliver(f);
    });
    takeLinkCounters(decoder_.counters());
    if (got) last_frame_ns_ = now;
    startRead();
  });
}

void SerialSource::startWatchdog() {
  int period_ms = std::max(1, options_.stall_ms / 4);
  watchdog_.expires_after(std::chrono::milliseconds(period_ms));
  watchdog_.async_wait([this](const asio::error_code& ec) {
    if (ec || stopping_ || !port_.is_open()) return;
    std::int64_t idle_ns = steadyNowNs() - last_frame_ns_;
    if (idle_ns >= static_cast<std::int64_t>(options_.stall_ms) * 1'000'000) {
      SourceState s = status().state;
      if (s == SourceState::Streaming)
        setStatus(SourceState::Stalled, "no frame for " + std::to_string(options_.stall_ms) + " ms");
    }
    startWatchdog();
  });
}

}  // namespace emalive::drivers
