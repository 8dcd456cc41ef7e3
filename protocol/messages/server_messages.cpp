#include "protocol/messages/server_messages.hpp"

#include <cmath>

namespace emalive::protocol {

using nlohmann::json;

json makeHello(const SessionInfo& s) {
  json sensors = json::array();
  for (const auto& x : s.sensors)
    sensors.push_back({{"name", x.name}, {"role", x.role}, {"channel", x.channel}});
  json streams = json::array({"coils", "bvh"});
  if (s.rig) streams.push_back("mesh");
  streams.push_back("status");
  if (s.live_palate) streams.push_back("palate");
  if (s.targets) streams.push_back("targets");
  if (s.template_tongue) streams.push_back("template");
  json hello = {{"type", "hello"},
                {"server", s.server},
                {"protocol", kProtocolVersion},
                {"source", {{"uri", s.source_uri}, {"kind", s.source_kind}, {"state", s.source_state}}},
                {"rate", s.rate_hz},
                {"sensors", sensors},
                {"reference_sensors", s.reference_sensors},
                {"streams", streams},
                {"control", {{"token_required", s.control_token_required}, {"enabled", s.commands_enabled}}}};
  if (s.rig)
    hello["rig"] = {{"name", s.rig->name},
                    {"mesh", "/api/mesh"},
                    {"tongue_vertices", s.rig->tongue_vertices},
                    {"jaw_vertices", s.rig->jaw_vertices}};
  else
    hello["rig"] = nullptr;
  if (s.replay)
    hello["replay"] = {{"duration_s", s.replay->duration_s}, {"seekable", s.replay->seekable}};
  else
    hello["replay"] = nullptr;
  return hello;
}

namespace {

json deviceJson(const DeviceStatusInfo& d) {
  json j = {{"model", d.model},
            {"layout", d.layout},
            {"frames", d.frames},
            {"sensors", d.sensors},
            {"transmitters", d.transmitters},
            {"nominal_rate_hz", d.nominal_rate_hz},
            {"measured_rate_hz", d.measured_rate_hz},
            {"labels", d.labels},
            {"peer", d.peer}};
  if (d.has_sweep) j["sweep"] = {{"recording", d.sweep_recording}, {"number", d.sweep_number}};
  else j["sweep"] = nullptr;
  return j;
}

json stagesJson(const std::vector<StageStatusInfo>& stages) {
  json a = json::array();
  for (const auto& st : stages) a.push_back({{"stage", st.stage}, {"p50", st.p50_ms}, {"p99", st.p99_ms}, {"frames", st.frames}});
  return a;
}

}  // namespace

json makeStatus(const StatusInfo& s) {
  json status = {
      {"type", "status"},
      {"t_sent", s.t_sent_s},
      {"source",
       {{"state", s.source.state},
        {"reason", s.source.reason},
        {"kind", s.source.kind},
        {"counters",
         {{"frames", s.source.frames},
          {"gaps", s.source.gaps},
          {"crc_errors", s.source.crc_errors},
          {"resyncs", s.source.resyncs},
          {"reconnects", s.source.reconnects},
          {"missing_frames", s.source.missing_frames},
          {"repeats", s.source.repeats},
          {"decode_errors", s.source.decode_errors},
          {"stalls", s.source.stalls},
          {"counter_resets", s.source.counter_resets}}},
        {"device", deviceJson(s.source.device)}}},
      {"pipeline",
       {{"frames", s.pipeline.frames},
        {"queue_drops", s.pipeline.queue_drops},
        {"solver_failures", s.pipeline.solver_failures}}},
      {"latency_ms",
       {{"processing_p50", s.latency.processing_p50_ms},
        {"processing_p99", s.latency.processing_p99_ms},
        {"send_p50", s.latency.send_p50_ms},
        {"send_p99", s.latency.send_p99_ms},
        {"queue_p50", s.latency.queue_p50_ms},
        {"queue_p99", s.latency.queue_p99_ms},
        {"total_p50", s.latency.total_p50_ms},
        {"total_p99", s.latency.total_p99_ms},
        {"stages", stagesJson(s.latency.stages)}}},
      {"recording",
       {{"active", s.recording.active},
        {"dir", s.recording.dir},
        {"sweep", s.recording.sweep},
        {"frames", s.recording.frames}}}};
  if (s.replay)
    status["replay"] = {{"paused", s.replay->paused},
                        {"speed", s.replay->speed},
                        {"position_s", s.replay->position_s},
                        {"duration_s", s.replay->duration_s}};
  else
    status["replay"] = nullptr;
  return status;
}

json withClient(json status, const ClientStatusInfo& c) {
  status["client"] = {{"sent", c.sent}, {"skipped", c.skipped}, {"rate", c.rate_hz}};
  return status;
}

std::string makeAck(const std::string& id, const json& result) {
  return json{{"type", "ack"}, {"id", id}, {"ok", true}, {"result", result}}.dump();
}

std::string makeNack(const std::string& id, ErrorCode code, const std::string& error) {
  return json{{"type", "ack"}, {"id", id}, {"ok", false}, {"code", toString(code)}, {"error", error}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string makeError(ErrorCode code, const std::string& message) {
  return json{{"type", "error"}, {"code", toString(code)}, {"message", message}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string makePalateMessage(const PalateMessageInfo& p) {
  json points = json::array();
  for (const auto& q : p.points_mm) {
    // 0.01 mm is far below the estimate's accuracy and keeps the message small.
    json pt = json::array();
    for (double v : q) pt.push_back(std::round(v * 100.0) / 100.0);
    points.push_back(std::move(pt));
  }
  return json{{"type", "palate"},
              {"source", "live"},
              {"points_mm", std::move(points)},
              {"segment_starts", p.segment_starts},
              {"samples", p.samples},
              {"coverage", p.coverage},
              {"x_range_mm", {p.x_min_mm, p.x_max_mm}}}
      .dump();
}

std::string makePong(double t_client, double t_server) {
  return json{{"type", "pong"}, {"t_client", t_client}, {"t_server", t_server}}.dump();
}

}  // namespace emalive::protocol
