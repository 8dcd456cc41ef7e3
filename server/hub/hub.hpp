#pragma once
// The network side of the daemon: one port for HTTP (web client, /api, /healthz, /metrics) and
// WebSocket streaming (docs/protocol.md). All socket work runs on the hub's one network thread;
// publish() may be called from any thread and never blocks on clients. Each client has a
// latest-frame slot: a client that cannot keep up skips frames (counted, reported to it) and
// never delays the others; one that stays overloaded is closed with 4000.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "server/hub/hub_types.hpp"
#include "server/hub/latency_stats.hpp"

namespace emalive::server {

struct HubCounters {
  std::atomic<std::uint64_t> clients{0};            // open WebSocket connections
  std::atomic<std::uint64_t> connections_total{0};
  std::atomic<std::uint64_t> rejected_total{0};     // handshakes refused (token, origin, limit)
  std::atomic<std::uint64_t> messages_sent{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> frames_published{0};
  std::atomic<std::uint64_t> frames_skipped{0};     // latest-frame slot overwrites, all clients
  std::atomic<std::uint64_t> hub_drops{0};          // frames dropped before fan-out (hub queue full)
  std::atomic<std::uint64_t> slow_closes{0};        // closed with 4000
  std::atomic<std::uint64_t> protocol_errors{0};    // error messages and policy closes
  std::atomic<std::uint64_t> http_requests{0};
};

class Hub {
 public:
  Hub(HubOptions options, HubHandler& handler);
  ~Hub();  // shutdown()
  Hub(const Hub&) = delete;
  Hub& operator=(const Hub&) = delete;

  // Binds and listens, then starts the network thread. Throws std::runtime_error naming the
  // address when it cannot listen.
  void start();
  // The port actually bound (after start()).
  std::uint16_t port() const;
  // Any thread; returns at once. Frames wait in a short bounded queue for the network thread.
  void publish(std::shared_ptr<const PublishedFrame> frame);
  // Any thread: send a status message to status subscribers now (source or recording change).
  void statusChanged();
  // Any thread: a new `target_set` message (docs/biofeedback.md), sent to `targets` subscribers
  // now (not with the next frame: a paused replay sends none) and kept for later subscribers.
  void setTargetSet(std::shared_ptr<const std::string> message);
  // Any thread: the source's rate changed (a network device told its rate once connected);
  // per-client decimation and the BVH frame time of new subscriptions use it.
  void setSourceRate(double rate_hz);
  // Stops accepting, closes every client with 1001, waits (bounded) for the closes, joins the
  // network thread. Idempotent; any thread but the network thread.
  void shutdown();

  const HubCounters& counters() const;
  const LatencyStats& sendLatency() const;   // publish() → handed to the socket
  const LatencyStats& totalLatency() const;  // device frame in → handed to the socket
  // The hub's /metrics lines (HELP/TYPE included).
  void appendMetrics(std::string& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace emalive::server
