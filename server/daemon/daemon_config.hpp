#pragma once
// The daemon's configuration: one JSON file (config/default.json, documented key by key in
// docs/configuration.md), validated at start. Unknown keys, wrong types and values out of range
// throw protocol::FormatError naming the file and the key ("http.port"). Command-line flags of
// `emalive serve` override single keys afterwards (applyOverrides + validate again).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace emalive::server {

struct DaemonConfig {
  std::string source = "replay:builtin?loop=1";  // a source URI (drivers/source_uri.hpp); builtin = the demo session
  std::string layout = "mngu0";                      // built-in sensor layout name

  std::string bind = "127.0.0.1";
  std::uint16_t port = 8080;
  std::string web_root;                              // empty: auto (see resolveWebRoot)
  std::vector<std::string> allowed_origins;          // empty: the server's own origins

  std::string viewer_token;
  std::string control_token;

  std::size_t max_clients = 256;
  std::size_t max_message_bytes = 64 * 1024;
  double messages_per_s = 50;
  double message_burst = 100;
  std::size_t client_buffer_bytes = 64 * 1024;
  double slow_client_close_s = 5;
  double ping_interval_s = 5;
  double pong_timeout_s = 15;

  std::size_t queue_frames = 256;
  // SCHED_FIFO priority (1-99) of the threads a frame passes through (source, processing, hub
  // network thread); 0: normal scheduling. Needs CAP_SYS_NICE; without it serve says so and goes on.
  int realtime_priority = 0;  // 1.28 s at 200 Hz: a device that stalls and then delivers its backlog at once loses nothing
  // Testing only (fault tests): extra time each frame's processing takes, to make it fall behind.
  int debug_processing_delay_us = 0;
  std::string coordinates = "head";  // "head" (head correction) or "autokal" (as solved)
  // HEADFRAME.json from `emalive biteplate`; "": the reference-coil rule applied to the first
  // frame in which every reference coil of the layout is solved.
  std::string head_frame;
  // PALATE.json from `emalive palate`: the measured palate contour sent to viewers in /api/mesh.
  std::string palate;
  std::string polarity = "new";      // T6 polarity of the device: "new" or "old"

  std::string recording_dir = "recordings";
  bool recording_start = false;      // start recording at launch
  int recording_sync_interval_ms = 1000;

  // Health (docs/protocol.md, /healthz): 503 once no frame with a pose arrived for this long
  // (not while a replay is paused); "degraded" above this recent share of failed solves.
  double health_max_frame_age_s = 2.0;
  double health_max_solver_failure_rate = 0.5;

  int mesh_keyframe_interval = 30;
  std::string rig = "demo";          // "demo": the built-in mngu0 demo rig (head coordinates); "": none; else a rig file
};

// Parses and validates a configuration object; `file` names it in errors.
DaemonConfig parseDaemonConfig(const nlohmann::json& json, const std::string& file);
// Reads, parses and validates a file.
DaemonConfig loadDaemonConfig(const std::filesystem::path& path);
// The same checks on a config built or changed in code (flags): throws FormatError with file
// "command line".
void validateDaemonConfig(const DaemonConfig& config, const std::string& file);
// The configuration as JSON (the shape of config/default.json).
nlohmann::json toJson(const DaemonConfig& config);

// True for 127.0.0.0/8, ::1 and "localhost".
bool isLoopbackAddress(const std::string& address);

// The web client folder: config.web_root if set, else defaultWebRoot() (data_folders.hpp:
// $EMALIVE_WEB_ROOT, ./web-client/dist, the installed share folder, the source tree; may not
// exist: the hub then serves a short page saying the client is not built).
std::filesystem::path resolveWebRoot(const DaemonConfig& config);

}  // namespace emalive::server
