#pragma once
// The daemon's configuration: one JSON file (config/default.json, documented key by key in
// docs/configuration.md), parsed once into typed parts, one per section of the file, each with
// its own validate(). Unknown keys, wrong types and values out of range throw
// protocol::FormatError naming the file and the key ("http.port"). Command-line flags of
// `emalive serve` override single fields afterwards (then DaemonConfig::validate again).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/core/model/ag500_geometry.hpp"
#include "server/daemon/health.hpp"
#include "server/hub/hub_types.hpp"

namespace emalive::server {

// The frame the pipeline streams: the head frame (head correction) or the device's as solved.
enum class Coordinates { Head, Autokal };
const char* toString(Coordinates coordinates);  // "head", "autokal" (the config and hello spelling)

// Section "http": where the hub listens and what it serves.
struct HttpConfig {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 8080;
  std::string web_root;                      // empty: auto (see resolveWebRoot)
  std::vector<std::string> allowed_origins;  // empty: the server's own origins
  void validate(const std::string& file) const;
};

// Section "pipeline": the frame queue, its threads and the coordinates it streams in.
struct PipelineConfig {
  // 1.28 s at 200 Hz: a device that stalls and then delivers its backlog at once loses nothing.
  std::size_t queue_frames = 256;
  // SCHED_FIFO priority (1-99) of the threads a frame passes through (source, processing, hub
  // network thread); 0: normal scheduling. Needs CAP_SYS_NICE; without it serve says so and goes on.
  int realtime_priority = 0;
  // Testing only (fault tests): extra time each frame's processing takes, to make it fall behind.
  int debug_processing_delay_us = 0;
  Coordinates coordinates = Coordinates::Head;
  // HEADFRAME.json from `emalive biteplate`; "": the reference-coil rule applied to the first
  // frame in which every reference coil of the layout is solved.
  std::string head_frame;
  // PALATE.json from `emalive palate`: the measured palate contour sent to viewers in /api/mesh.
  std::string palate;
  void validate(const std::string& file) const;
};

// Section "solver".
struct SolverConfig {
  core::T6Polarity polarity = core::T6Polarity::New;  // T6 polarity of the device: "new" or "old"
};

// Section "recording".
struct RecorderConfig {
  std::string dir = "recordings";
  bool start = false;  // start recording at launch
  int sync_interval_ms = 1000;
  void validate(const std::string& file) const;
};

// Section "stream".
struct StreamConfig {
  int mesh_keyframe_interval = 30;
  void validate(const std::string& file) const;
};

struct DaemonConfig {
  std::string source = "replay:builtin?loop=1";  // a source URI (drivers/source_uri.hpp); builtin = the demo session
  std::string layout = "mngu0";                  // sensor layout name or file
  std::string rig = "demo";  // "demo": the built-in mngu0 demo rig (head coordinates); "": none; else a rig file
  std::string targets;       // a biofeedback target set file (docs/biofeedback.md); "": none at start

  HttpConfig http;
  AccessTokens security;    // section "security" (server/hub/hub_types.hpp)
  ClientLimits limits;      // section "limits"
  PipelineConfig pipeline;
  SolverConfig solver;
  RecorderConfig recording;
  // Health (docs/protocol.md, /healthz): 503 once no frame with a pose arrived for this long
  // (not while a replay is paused); "degraded" above this recent share of failed solves.
  HealthLimits health;
  StreamConfig stream;

  // Every part's validate(), then the rules across parts; `file` names the origin in errors
  // ("config.json", "command line").
  void validate(const std::string& file) const;
};

// Parses and validates a configuration object; `file` names it in errors.
DaemonConfig parseDaemonConfig(const nlohmann::json& json, const std::string& file);
// Reads, parses and validates a file.
DaemonConfig loadDaemonConfig(const std::filesystem::path& path);
// The configuration as JSON (the shape of config/default.json).
nlohmann::json toJson(const DaemonConfig& config);

// True for 127.0.0.0/8, ::1 and "localhost".
bool isLoopbackAddress(const std::string& address);

// The web client folder: http.web_root if set, else defaultWebRoot() (data_folders.hpp:
// $EMALIVE_WEB_ROOT, ./web-client/dist, the installed share folder, the source tree; may not
// exist: the hub then serves a short page saying the client is not built).
std::filesystem::path resolveWebRoot(const DaemonConfig& config);

}  // namespace emalive::server
