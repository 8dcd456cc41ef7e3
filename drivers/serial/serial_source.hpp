#pragma once
// Device link over a serial line (or a PTY): Asio serial_port, 8N1, baud and flow control from
// the options. One thread runs an io_context that opens the port, reads into the link decoder and
// watches for stalls. When the port fails or vanishes (read error, device gone) it closes it,
// reports Disconnected with the reason, and reopens with backoff (100 ms doubling up to
// max_backoff_ms) until the port is back or stop() is called.
#include <asio/io_context.hpp>
#include <asio/serial_port.hpp>
#include <asio/steady_timer.hpp>
#include <array>
#include <atomic>
#include <thread>

#include "drivers/source_base.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/link/link_decoder.hpp"

namespace emalive::drivers {

class SerialSource : public SourceBase {
 public:
  explicit SerialSource(const SerialOptions& options);
  ~SerialSource() override;

  void start(FrameSink& sink) override;
  void stop() override;
  double rateHz() const override { return protocol::kAg500RateHz; }
  std::optional<protocol::FrameKind> frameKind() const override { return protocol::FrameKind::Amplitudes; }

 private:
  void run();
  void tryOpen();
  void scheduleReopen(const std::string& reason);
  void startRead();
  void startWatchdog();

  SerialOptions options_;
  asio::io_context io_;
  asio::serial_port port_;
  asio::steady_timer reopen_timer_;
  asio::steady_timer watchdog_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  bool ever_opened_ = false;
  int backoff_ms_ = 100;
  std::int64_t last_frame_ns_ = 0;
  protocol::link::LinkDecoder decoder_;
  std::array<std::uint8_t, 4096> buf_{};
};

}  // namespace emalive::drivers
