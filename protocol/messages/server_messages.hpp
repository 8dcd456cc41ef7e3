#pragma once
// Builders of the server → client JSON messages other than the frame streams (docs/protocol.md):
// hello, status, ack, error, pong. They take plain structs so that the daemon fills them from
// its own state and the hub never formats JSON by hand.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/messages/client_message.hpp"

namespace emalive::protocol {

constexpr int kProtocolVersion = 1;

struct SensorInfo {
  std::string name;  // e.g. "T1"
  std::string role;  // e.g. "tongue_tip", "reference"
  int channel = 0;   // 1-based device channel
};

struct RigInfo {
  std::string name;
  std::size_t tongue_vertices = 0;
  std::size_t jaw_vertices = 0;
};

struct ReplayInfo {
  double duration_s = 0.0;
  bool seekable = true;
};

struct SessionInfo {
  std::string server;       // "emalive 0.1.0"
  std::string source_uri;
  std::string source_kind;  // replay, serial, usb, synth
  std::string source_state;
  double rate_hz = 200.0;
  std::vector<SensorInfo> sensors;
  std::vector<std::string> reference_sensors;
  std::optional<RigInfo> rig;
  bool control_token_required = false;
  bool commands_enabled = true;  // false: a viewer token without a control token (docs/security.md)
  std::optional<ReplayInfo> replay;
  bool live_palate = false;  // the `palate` stream is offered
  bool targets = false;      // the `targets` stream is offered (docs/biofeedback.md)
  bool template_tongue = false;  // the `template` stream is offered (template_start)
};

// The hello object (also served as /api/session).
nlohmann::json makeHello(const SessionInfo& session);

// The status's source.device object: what the source knows of its device.
struct DeviceStatusInfo {
  std::string model, layout, frames;
  int sensors = 0, transmitters = 0;
  double nominal_rate_hz = 0, measured_rate_hz = 0;
  bool has_sweep = false, sweep_recording = false;
  std::uint32_t sweep_number = 0;
  std::vector<std::string> labels;
  std::string peer;
};
struct SourceStatusInfo {
  std::string state, reason, kind;
  std::uint64_t frames = 0, gaps = 0, crc_errors = 0, resyncs = 0, reconnects = 0;
  std::uint64_t missing_frames = 0, repeats = 0, decode_errors = 0, stalls = 0, counter_resets = 0;
  DeviceStatusInfo device;
};
struct PipelineStatusInfo {
  std::uint64_t frames = 0, queue_drops = 0, solver_failures = 0;
};
struct StageStatusInfo {
  std::string stage;
  double p50_ms = 0, p99_ms = 0;
  std::uint64_t frames = 0;  // frames the stage ran on
};
struct LatencyStatusInfo {
  double processing_p50_ms = 0, processing_p99_ms = 0, send_p50_ms = 0, send_p99_ms = 0;
  double queue_p50_ms = 0, queue_p99_ms = 0;  // device frame in -> processing starts
  double total_p50_ms = 0, total_p99_ms = 0;  // device frame in -> handed to a client's socket
  std::vector<StageStatusInfo> stages;  // in processing order
};
struct RecordingStatusInfo {
  bool active = false;
  std::string dir, sweep;
  std::uint64_t frames = 0;
};
struct ReplayStatusInfo {
  bool paused = false;
  double speed = 1.0, position_s = 0.0, duration_s = 0.0;
};
struct ClientStatusInfo {
  std::uint64_t sent = 0, skipped = 0;
  double rate_hz = 0.0;
};
struct StatusInfo {
  double t_sent_s = 0.0;
  SourceStatusInfo source;
  PipelineStatusInfo pipeline;
  LatencyStatusInfo latency;
  RecordingStatusInfo recording;
  std::optional<ReplayStatusInfo> replay;
};

// The status object without the per-client part; withClient adds "client" to a copy.
nlohmann::json makeStatus(const StatusInfo& status);
nlohmann::json withClient(nlohmann::json status, const ClientStatusInfo& client);

std::string makeAck(const std::string& id, const nlohmann::json& result);
// A failed command: {"type":"ack","id":…,"ok":false,"code":"…","error":"…"}.
std::string makeNack(const std::string& id, ErrorCode code, const std::string& error);
std::string makeError(ErrorCode code, const std::string& message);
std::string makePong(double t_client, double t_server);

// The live palate estimate (docs/protocol.md, "palate"): the contour in the midsagittal plane,
// head frame, mm, anterior to posterior, split into unbroken pieces at segment_starts.
struct PalateMessageInfo {
  std::vector<std::array<double, 3>> points_mm;
  std::vector<int> segment_starts;
  std::int64_t samples = 0;
  double coverage = 0.0;  // covered share of the spanned x range, 0..1
  double x_min_mm = 0.0, x_max_mm = 0.0;
};
std::string makePalateMessage(const PalateMessageInfo& palate);

}  // namespace emalive::protocol
