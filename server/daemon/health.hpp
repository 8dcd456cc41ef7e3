#pragma once
// The daemon's health (GET /healthz, /healthz?verbose, /api/health; docs/protocol.md): what a
// monitoring system needs to tell a session that delivers usable data from one that only looks
// alive. Pure: the daemon gathers HealthInputs, evaluateHealth decides.
//
//   unhealthy (503): the pipeline is not running; the source is in error or disconnected, or has
//     finished its replay; no valid frame (a frame with at least one sensor pose) for longer than
//     health.max_frame_age_s while not paused (a corrupted link, a stalled device, amplitudes that
//     fit nothing); the recording has failed (it names the file).
//   degraded (200, "degraded: ..."): the recent share of solvable sensor samples the solver
//     could not place is above health.max_solver_failure_rate; the recording lost frames to a
//     full queue.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace emalive::server {

// Config section "health".
struct HealthLimits {
  double max_frame_age_s = 2.0;
  double max_solver_failure_rate = 0.5;
  // Throws protocol::FormatError naming `file` and the key (health.*).
  void validate(const std::string& file) const;
};

struct HealthInputs {
  bool running = false;
  std::string source_state;   // drivers::toString(SourceState)
  std::string source_reason;
  bool source_finished = false;
  bool paused = false;         // a replay paused by a command: no frames is expected
  bool any_valid_frame = false;
  double valid_frame_age_s = 0;  // since the last valid frame, or since start before the first
  std::uint64_t frames = 0, crc_errors = 0, decode_errors = 0, gaps = 0, stalls = 0, reconnects = 0;
  // Recent share of sensor samples with valid input that got no pose; nullopt: nothing is solved
  // (pose sources).
  std::optional<double> solver_failure_rate;
  bool recording = false;
  std::string recording_error;
  std::uint64_t recording_dropped = 0;
  std::uint64_t clients = 0, slow_client_closes = 0;
};

struct HealthReport {
  enum class Level { Ok, Degraded, Unhealthy };
  Level level = Level::Ok;
  std::vector<std::string> reasons;  // empty when ok

  bool serving() const { return level != Level::Unhealthy; }  // HTTP 200, else 503
  // The /healthz body: "ok", "degraded: r1; r2" or "r1; r2".
  std::string summary() const;
};

const char* toString(HealthReport::Level level);

HealthReport evaluateHealth(const HealthInputs& in, const HealthLimits& limits);

// The /api/health (and /healthz?verbose) body: {"status", "reasons", "parts": {"source",
// "solver", "recording", "clients"}} with each part's state and figures.
nlohmann::json healthJson(const HealthReport& report, const HealthInputs& in, const HealthLimits& limits);

}  // namespace emalive::server
