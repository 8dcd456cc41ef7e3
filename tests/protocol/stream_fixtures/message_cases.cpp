// Server → client JSON fixtures from protocol/messages/server_messages: hello (replay with a rig;
// live without one, control token required), status (replay, recording, per-client part; a
// stalled live source), ack, failed ack, error, pong. "expected" holds the values the builders
// were given, in the viewer's normalised field names (web-client/src/protocol/messages.js).
#include "protocol/messages/server_messages.hpp"
#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

namespace emalive::fixtures {
namespace {

using nlohmann::json;
namespace p = emalive::protocol;

p::SessionInfo session(bool replay) {
  p::SessionInfo s;
  s.server = "emalive 0.1.0";
  s.source_uri = replay ? "replay:/data/mngu0/0001.amp" : "serial:/dev/ttyUSB0";
  s.source_kind = replay ? "replay" : "serial";
  s.source_state = replay ? "streaming" : "connecting";
  s.rate_hz = 200.0;
  const char* names[] = {"T1", "T2", "T3", "JAW", "UL", "LL", "REF_L", "REF_R", "NOSE", "UI"};
  const char* roles[] = {"tongue_tip", "tongue_blade", "tongue_dorsum", "jaw", "upper_lip", "lower_lip",
                         "reference", "reference", "reference", "reference"};
  for (int i = 0; i < 10; ++i) s.sensors.push_back({names[i], roles[i], i + 1});
  s.reference_sensors = {"REF_L", "REF_R", "NOSE", "UI"};
  if (replay) {
    s.rig = p::RigInfo{"mngu0-demo", 3122, 1800};
    s.replay = p::ReplayInfo{61.25, true};
  } else {
    s.control_token_required = true;
  }
  return s;
}

json expectedHello(const p::SessionInfo& s) {
  json sensors = json::array();
  for (const auto& x : s.sensors) sensors.push_back({{"name", x.name}, {"role", x.role}, {"channel", x.channel}});
  json streams = json::array({"coils", "bvh"});
  if (s.rig) streams.push_back("mesh");
  streams.push_back("status");
  return {{"server", s.server},
          {"rate", s.rate_hz},
          {"source", {{"uri", s.source_uri}, {"kind", s.source_kind}, {"state", s.source_state}}},
          {"sensors", sensors},
          {"referenceSensors", s.reference_sensors},
          {"rig", s.rig ? json{{"name", s.rig->name}, {"mesh", "/api/mesh"}, {"tongue_vertices", s.rig->tongue_vertices},
                               {"jaw_vertices", s.rig->jaw_vertices}}
                        : json(nullptr)},
          {"streams", streams},
          {"tokenRequired", s.control_token_required},
          {"commandsEnabled", s.commands_enabled},
          {"replay", s.replay ? json{{"duration_s", s.replay->duration_s}, {"seekable", s.replay->seekable}} : json(nullptr)}};
}

p::StatusInfo status(bool replay) {
  p::StatusInfo s;
  s.t_sent_s = 1765640000.123;
  s.source.state = replay ? "streaming" : "stalled";
  s.source.reason = replay ? "" : "no frame for 1.5 s";
  s.source.kind = replay ? "replay" : "serial";
  s.source.frames = 12000;
  s.source.gaps = 3;
  s.source.crc_errors = 1;
  s.source.resyncs = 2;
  s.source.reconnects = replay ? 0u : 4u;
  s.source.device.model = replay ? "replay" : "AG500 (device link over serial)";
  s.source.device.frames = "amplitudes";
  s.source.device.sensors = 12;
  s.source.device.transmitters = 6;
  s.source.device.nominal_rate_hz = 200;
  s.source.device.measured_rate_hz = 200.01;
  s.pipeline = {11990, 10, 7};
  s.latency.processing_p50_ms = 0.21;
  s.latency.processing_p99_ms = 0.48;
  s.latency.send_p50_ms = 0.05;
  s.latency.send_p99_ms = 0.2;
  s.latency.stages = {{"solve", 0.15, 0.3, 11990}, {"head", 0.01, 0.02, 11990}, {"rig", 0.05, 0.12, 11990}};
  if (replay) {
    s.recording = {true, "/data/session1", "0002.amp", 11000};
    s.replay = p::ReplayStatusInfo{true, 0.5, 12.5, 61.25};
  }
  return s;
}

json expectedStatus(const p::StatusInfo& s, const p::ClientStatusInfo& c) {
  return {{"tSent", s.t_sent_s},
          {"sourceState", s.source.state}, {"sourceReason", s.source.reason}, {"sourceKind", s.source.kind},
          {"sourceFrames", s.source.frames}, {"gaps", s.source.gaps}, {"crcErrors", s.source.crc_errors},
          {"resyncs", s.source.resyncs}, {"reconnects", s.source.reconnects},
          {"pipelineFrames", s.pipeline.frames}, {"queueDrops", s.pipeline.queue_drops},
          {"solverFailures", s.pipeline.solver_failures},
          {"processingP50Ms", s.latency.processing_p50_ms}, {"processingP99Ms", s.latency.processing_p99_ms},
          {"recording", {{"active", s.recording.active}, {"dir", s.recording.dir}, {"sweep", s.recording.sweep},
                         {"frames", s.recording.frames}}},
          {"replay", s.replay ? json{{"paused", s.replay->paused}, {"speed", s.replay->speed},
                                     {"positionS", s.replay->position_s}, {"durationS", s.replay->duration_s}}
                              : json(nullptr)},
          {"clientSent", c.sent}, {"clientSkipped", c.skipped}, {"clientRate", c.rate_hz}};
}

void add(FixtureWriter& w, const std::string& name, const std::string& text, json expected) {
  w.addCase({{"name", name}, {"type", "server_json"}, {"files", {w.file(name + ".json", text)}},
             {"expected", std::move(expected)}});
}

}  // namespace

void addServerMessageCases(FixtureWriter& w) {
  for (bool replay : {true, false}) {
    const p::SessionInfo s = session(replay);
    add(w, replay ? "hello_replay" : "hello_live", p::makeHello(s).dump(), {{"type", "hello"}, {"hello", expectedHello(s)}});
    const p::StatusInfo st = status(replay);
    const p::ClientStatusInfo c{3600, replay ? 2u : 0u, 200.0 / 3.0};
    add(w, replay ? "status_replay" : "status_live", p::withClient(p::makeStatus(st), c).dump(),
        {{"type", "status"}, {"status", expectedStatus(st, c)}});
  }
  add(w, "ack_ok", p::makeAck("c17", {{"paused", true}}),
      {{"type", "ack"}, {"id", "c17"}, {"ok", true}, {"result", {{"paused", true}}}});
  add(w, "ack_failed", p::makeNack("c18", p::ErrorCode::BadMessage, "seek position 900 s is beyond the end (61.25 s)"),
      {{"type", "ack"}, {"id", "c18"}, {"ok", false}, {"code", "bad_message"}, {"error", "seek position 900 s is beyond the end (61.25 s)"}});
  add(w, "error", p::makeError(p::ErrorCode::BadMessage, "subscribe: 'streams' must be an array of strings"),
      {{"type", "error"}, {"code", "bad_message"}, {"message", "subscribe: 'streams' must be an array of strings"}});
  add(w, "pong", p::makePong(123.4, 1765640000.125), {{"type", "pong"}, {"t_client", 123.4}, {"t_server", 1765640000.125}});
}

}  // namespace emalive::fixtures
