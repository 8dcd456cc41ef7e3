#pragma once
// Base of the sources that talk to a device's real-time server over TCP (Carstens cs5recorder,
// NDI Wave RTC3D): one thread runs an Asio io_context that connects (with a timeout), hands the
// connection to the protocol (onConnected, onBytes), watches it, and reconnects when it is lost.
//
//   - connect: resolve HOST, connect within connect_timeout_ms, TCP_NODELAY (both vendors'
//     clients set it: every frame is small and late is useless);
//   - stall: no frame delivered for stall_ms while streaming -> state Stalled (counted), back to
//     Streaming with the next frame;
//   - silence: connected but no byte at all for silence_timeout_ms (a peer that stopped
//     mid-packet, a dead link that TCP has not noticed) -> the connection is dropped;
//   - loss (read/write error, peer closed, protocol error, silence): close, state Disconnected
//     with the reason, reconnect after 100 ms, doubling up to max_backoff_ms; every successful
//     reconnection is counted.
// stop() asks the protocol for its goodbye (onStopping, e.g. RTC3D's Bye), gives it up to 200 ms
// to be written, closes and joins. No sink callback after stop() returns.
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/steady_timer.hpp>
#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <string>
#include <thread>

#include "drivers/source_base.hpp"

namespace emalive::drivers {

struct NetworkOptions {
  std::string host;
  std::uint16_t port = 0;
  int connect_timeout_ms = 2000;
  int stall_ms = 200;             // no frame for this long while streaming: Stalled
  int silence_timeout_ms = 3000;  // no byte at all for this long while connected: reconnect
  int max_backoff_ms = 2000;      // reconnect attempts: 100 ms, 200 ms, ... up to this
};

class TcpDeviceSource : public SourceBase {
 public:
  ~TcpDeviceSource() override;  // derived classes call stop() in their own destructor
  void start(FrameSink& sink) final;
  void stop() final;

 protected:
  explicit TcpDeviceSource(NetworkOptions options);

  // ---- the protocol's side; all run on the source thread ----
  // The connection is up: send the opening commands (send()).
  virtual void onConnected() = 0;
  // Bytes arrived (any split: a packet may come in pieces or several at once).
  virtual void onBytes(const std::uint8_t* data, std::size_t n) = 0;
  // The connection is gone (before a reconnect or at stop): reset the protocol's state.
  virtual void onDisconnected() {}
  // stop() was called while connected: queue a goodbye with send() (optional).
  virtual void onStopping() {}

  // ---- services for the protocol; source thread only ----
  // Queues bytes for writing, in order.
  void send(std::string bytes);
  // Ends the connection: Disconnected with the reason, then reconnect with backoff.
  void dropConnection(const std::string& reason);
  // A frame was delivered (resets the stall watchdog). deliver() itself does not know the
  // protocol's notion of a frame, so the protocol calls this next to deliver().
  void noteFrame();
  bool connected() const { return connected_; }
  asio::io_context& io() { return io_; }
  const NetworkOptions& networkOptions() const { return options_; }
  std::string peer() const { return options_.host + ":" + std::to_string(options_.port); }

 private:
  void run();
  void connect();
  void onConnect(const asio::error_code& ec);
  void startRead();
  void startWrite();
  void scheduleReconnect(const std::string& reason);
  void startWatchdog();
  void closeSocket();
  void shutdown();

  NetworkOptions options_;
  asio::io_context io_;
  asio::ip::tcp::socket socket_;
  asio::ip::tcp::resolver resolver_;
  asio::steady_timer connect_timer_, reconnect_timer_, watchdog_, goodbye_timer_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  bool connected_ = false;
  bool connecting_ = false;
  bool ever_connected_ = false;
  bool writing_ = false;
  int backoff_ms_ = 100;
  unsigned generation_ = 0;  // bumped at every connection: stale handlers see a different one
  std::int64_t last_frame_ns_ = 0, last_byte_ns_ = 0;
  std::deque<std::string> out_;
  std::array<std::uint8_t, 16384> buf_{};
};

}  // namespace emalive::drivers
