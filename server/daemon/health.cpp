#include "server/daemon/health.hpp"

#include "protocol/config_check.hpp"

#include <cstdio>

namespace emalive::server {

void HealthLimits::validate(const std::string& file) const {
  protocol::requireInRange(file, "health.max_frame_age_s", max_frame_age_s, 0.1, 3600);
  protocol::requireInRange(file, "health.max_solver_failure_rate", max_solver_failure_rate, 0, 1);
}


namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

std::string percent(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", share * 100.0);
  return buf;
}

// What the source has counted that explains an absence of valid frames, e.g.
// "3273 CRC errors, 2 stalls"; empty when it counted nothing.
std::string sourceTroubles(const HealthInputs& in) {
  std::string out;
  const auto add = [&](std::uint64_t n, const char* what) {
    if (n == 0) return;
    if (!out.empty()) out += ", ";
    out += std::to_string(n) + " " + what;
  };
  add(in.crc_errors, "CRC errors");
  add(in.decode_errors, "decode errors");
  add(in.stalls, "stalls");
  add(in.reconnects, "reconnects");
  return out;
}

bool sourceDown(const HealthInputs& in) { return in.source_state == "error" || in.source_state == "disconnected"; }

bool frameTooOld(const HealthInputs& in, const HealthLimits& limits) {
  return !in.paused && !in.source_finished && in.valid_frame_age_s > limits.max_frame_age_s;
}

}  // namespace

const char* toString(HealthReport::Level level) {
  switch (level) {
    case HealthReport::Level::Ok: return "ok";
    case HealthReport::Level::Degraded: return "degraded";
    case HealthReport::Level::Unhealthy: return "unhealthy";
  }
  return "unknown";
}

std::string HealthReport::summary() const {
  if (level == Level::Ok) return "ok";
  std::string out = level == Level::Degraded ? "degraded: " : "";
  for (std::size_t i = 0; i < reasons.size(); ++i) out += (i ? "; " : "") + reasons[i];
  return out;
}

HealthReport evaluateHealth(const HealthInputs& in, const HealthLimits& limits) {
  std::vector<std::string> unhealthy, degraded;
  if (!in.running) unhealthy.push_back("pipeline not running");
  if (sourceDown(in))
    unhealthy.push_back("source " + in.source_state + (in.source_reason.empty() ? "" : ": " + in.source_reason));
  if (in.source_finished) unhealthy.push_back("source finished (end of the replay)");
  if (in.running && !sourceDown(in) && frameTooOld(in, limits)) {
    std::string why = (in.any_valid_frame ? "no valid frame for " : "no valid frame since start, ") +
                      seconds(in.valid_frame_age_s) + " (limit " + seconds(limits.max_frame_age_s) + "; source " +
                      in.source_state + (in.source_reason.empty() ? "" : ": " + in.source_reason);
    const std::string troubles = sourceTroubles(in);
    if (!troubles.empty()) why += "; " + troubles;
    if (in.solver_failure_rate && *in.solver_failure_rate > 0)
      why += "; the solver places no pose for " + percent(*in.solver_failure_rate) + " of sensor samples";
    unhealthy.push_back(why + ")");
  }
  if (!in.recording_error.empty()) unhealthy.push_back("recording failed: " + in.recording_error);
  if (in.solver_failure_rate && *in.solver_failure_rate > limits.max_solver_failure_rate)
    degraded.push_back("solver fails " + percent(*in.solver_failure_rate) + " of sensor samples (limit " +
                       percent(limits.max_solver_failure_rate) + ")");
  if (in.recording_dropped > 0)
    degraded.push_back("recording lost " + std::to_string(in.recording_dropped) + " frames to a full queue");

  HealthReport r;
  if (!unhealthy.empty()) {
    r.level = HealthReport::Level::Unhealthy;
    r.reasons = std::move(unhealthy);
    r.reasons.insert(r.reasons.end(), degraded.begin(), degraded.end());
  } else if (!degraded.empty()) {
    r.level = HealthReport::Level::Degraded;
    r.reasons = std::move(degraded);
  }
  return r;
}

nlohmann::json healthJson(const HealthReport& report, const HealthInputs& in, const HealthLimits& limits) {
  using nlohmann::json;
  const bool too_old = frameTooOld(in, limits);
  std::string source_state = "ok";
  if (sourceDown(in) || in.source_finished || (in.running && too_old)) source_state = "unhealthy";
  else if (in.paused) source_state = "paused";
  json source = {{"state", source_state},
                 {"source_state", in.source_state},
                 {"reason", in.source_reason},
                 {"valid_frame_age_s", in.valid_frame_age_s},
                 {"any_valid_frame", in.any_valid_frame},
                 {"max_frame_age_s", limits.max_frame_age_s},
                 {"frames", in.frames},
                 {"crc_errors", in.crc_errors},
                 {"decode_errors", in.decode_errors},
                 {"gaps", in.gaps},
                 {"stalls", in.stalls},
                 {"reconnects", in.reconnects}};
  json solver = {{"max_failure_rate", limits.max_solver_failure_rate}};
  if (in.solver_failure_rate) {
    solver["failure_rate"] = *in.solver_failure_rate;
    solver["state"] = *in.solver_failure_rate > limits.max_solver_failure_rate ? "degraded" : "ok";
  } else {
    solver["failure_rate"] = nullptr;
    solver["state"] = "not used";  // a pose source: the device solves
  }
  std::string rec_state = !in.recording ? "off" : !in.recording_error.empty() ? "unhealthy"
                                                  : in.recording_dropped ? "degraded" : "ok";
  json recording = {{"state", rec_state}, {"active", in.recording}, {"dropped_frames", in.recording_dropped}};
  if (!in.recording_error.empty()) recording["error"] = in.recording_error;
  json clients = {{"state", "ok"}, {"connected", in.clients}, {"slow_client_closes", in.slow_client_closes}};
  return {{"status", toString(report.level)},
          {"reasons", report.reasons},
          {"running", in.running},
          {"parts", {{"source", source}, {"solver", solver}, {"recording", recording}, {"clients", clients}}}};
}

}  // namespace emalive::server
