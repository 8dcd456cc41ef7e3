#pragma once
// What the hub exchanges with the daemon, free of WebSocket++: its options, one frame ready for
// fan-out, and the handler through which it asks the daemon for session data and commands.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/messages/client_message.hpp"
#include "protocol/messages/coils_encoder.hpp"
#include "protocol/messages/mesh_encoder.hpp"

namespace emalive::server {

// Who may watch and who may command (config section "security"; docs/security.md).
struct AccessTokens {
  std::string viewer_token;   // empty: none needed (loopback only, checked by the daemon)
  std::string control_token;  // empty: commands need no token
  // True when the server takes no commands at all: a viewer token is set without a control token.
  bool commandsDisabled() const { return !viewer_token.empty() && control_token.empty(); }
  // Throws protocol::FormatError naming `file` and the key (security.*).
  void validate(const std::string& file) const;
};

// What one client may cost the server (config section "limits"; the names are its keys).
struct ClientLimits {
  std::size_t max_clients = 256;               // more WebSocket clients: HTTP 503
  std::size_t max_message_bytes = 64 * 1024;   // larger client messages: close 1009
  double messages_per_s = 50.0;                // client message token bucket
  double message_burst = 100.0;
  std::size_t client_buffer_bytes = 64 * 1024; // queued above this: hold frames in the slot
  double slow_client_close_s = 5.0;            // queued above the limit this long: close 4000
  double ping_interval_s = 5.0;
  double pong_timeout_s = 15.0;                // nothing heard for this long: close
  // Throws protocol::FormatError naming `file` and the key (limits.*).
  void validate(const std::string& file) const;
};

struct HubOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;             // 0: any free port (tests); see Hub::port()
  std::vector<std::string> allowed_origins;  // empty: http://127.0.0.1:P, http://localhost:P, the bind address
  std::filesystem::path static_root;     // the built web client (web-client/dist)
  AccessTokens tokens;
  ClientLimits limits;
  double source_rate_hz = 200.0;         // for the per-client decimation
  int mesh_keyframe_interval = 30;
  int realtime_priority = 0;             // SCHED_FIFO priority of the network thread (0: normal)
};

// One processed frame, encoded once for every client (t_sent is patched per client).
struct PublishedFrame {
  protocol::FrameTimes times;
  std::int64_t t_received_ns = 0;   // steady clock, device frame in (for the latency figures)
  std::int64_t t_published_ns = 0;  // steady clock, handed to the hub
  protocol::CoilsJson coils_json;
  std::string coils_binary;
  std::string bvh_line;             // empty: no bvh line for this frame
  std::shared_ptr<const protocol::MeshFrame> mesh;  // null: no rig
  // A new live palate estimate (the `palate` text message), at most about once a second;
  // empty on most frames. The hub keeps the latest for clients that subscribe later.
  std::shared_ptr<const std::string> palate_message;
  // Biofeedback (docs/biofeedback.md), to `targets` subscribers: the per-frame scores (at the
  // subscriber's rate, empty without a target set), the events this frame caused (every one,
  // never decimated) and a new target set (kept for clients that subscribe later).
  std::string targets_message;
  std::vector<std::string> target_events;
  std::shared_ptr<const std::string> target_set_message;
  // The template tongue (the `template` stream), when one plays: its coils (JSON text) and its
  // mesh (a binary kind-3 message, float32; t_sent patched per client). Empty otherwise.
  std::string template_message;
  std::string template_mesh;
};

struct CommandOutcome {
  bool ok = true;
  nlohmann::json result = nlohmann::json::object();
  protocol::ErrorCode code = protocol::ErrorCode::BadMessage;  // when !ok
  std::string error;
};

inline constexpr const char* kCommandsDisabledText =
    "commands are disabled: this server has a viewer token but no control token (security.control_token)";

// GET /healthz and /api/health (docs/protocol.md).
struct HealthReply {
  bool serving = true;   // 200, else 503
  std::string summary;   // the /healthz body: "ok", "degraded: ...", or the reasons
  nlohmann::json detail; // the /api/health body
};

// The daemon's side. Every call comes from the hub's network thread: keep them short and
// thread-safe with respect to the daemon's own threads.
class HubHandler {
 public:
  virtual ~HubHandler() = default;
  virtual nlohmann::json session() = 0;                      // the hello object
  virtual std::string meshTopology() = 0;                    // /api/mesh body; empty: no rig
  virtual nlohmann::json status() = 0;                       // status without "client"
  virtual std::string metrics() = 0;                         // the daemon's /metrics lines
  virtual HealthReply health() = 0;
  virtual std::string bvhHeader(double frame_rate_hz) = 0;   // empty: no bvh stream
  virtual CommandOutcome command(const protocol::CommandRequest& command) = 0;
};

}  // namespace emalive::server
