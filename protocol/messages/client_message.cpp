#include "protocol/messages/client_message.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace emalive::protocol {
namespace {

using nlohmann::json;

struct Invalid {
  ErrorCode code;
  std::string message;
};

[[noreturn]] void bad(std::string message) { throw Invalid{ErrorCode::BadMessage, std::move(message)}; }

const json* field(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

double finiteNumber(const json& v, const std::string& what) {
  if (!v.is_number()) bad(what + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) bad(what + " must be finite");
  return x;
}

SubscribeRequest parseSubscribe(const json& msg) {
  SubscribeRequest r;
  const json* streams = field(msg, "streams");
  if (!streams || !streams->is_array()) bad("subscribe: 'streams' must be an array of strings");
  for (const json& s : *streams) {
    if (!s.is_string()) bad("subscribe: 'streams' must be an array of strings");
    const auto& name = s.get_ref<const std::string&>();
    if (name == "coils") r.coils = true;
    else if (name == "bvh") r.bvh = true;
    else if (name == "mesh") r.mesh = true;
    else if (name == "status") r.status = true;
    else if (name == "palate") r.palate = true;
    else if (name == "targets") r.targets = true;
    else if (name == "template") r.template_stream = true;
    else bad("subscribe: unknown stream '" + name.substr(0, 32) + "' (expected coils, bvh, mesh, status, palate, targets, template)");
  }
  if (const json* f = field(msg, "format")) {
    if (*f == "binary") r.format = StreamFormat::Binary;
    else if (*f == "json") r.format = StreamFormat::Json;
    else bad("subscribe: 'format' must be \"binary\" or \"json\"");
  }
  if (const json* rate = field(msg, "rate"); rate && !rate->is_null()) {
    const double hz = finiteNumber(*rate, "subscribe: 'rate'");
    if (!(hz >= kMinSubscribeRateHz && hz <= kMaxSubscribeRateHz)) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "subscribe: 'rate' must be between %g and %g Hz (got %g)", kMinSubscribeRateHz,
                    kMaxSubscribeRateHz, hz);
      bad(buf);
    }
    r.rate_hz = hz;
  }
  if (const json* e = field(msg, "mesh_encoding")) {
    if (*e == "float32") r.mesh_encoding = MeshEncoding::Float32;
    else if (*e == "int16") r.mesh_encoding = MeshEncoding::Int16;
    else bad("subscribe: 'mesh_encoding' must be \"float32\" or \"int16\"");
  }
  return r;
}

PingRequest parsePing(const json& msg) {
  PingRequest r;
  if (const json* t = field(msg, "t_client"); t && !t->is_null())
    r.t_client = finiteNumber(*t, "ping: 't_client'");
  return r;
}

// The id and token every command carries.
void parseIdAndToken(const json& msg, CommandRequest& r, std::string& id_out, const char* what) {
  const json* id = field(msg, "id");
  if (!id || !id->is_string()) bad(std::string(what) + ": 'id' must be a string");
  r.id = id->get<std::string>();
  if (r.id.size() > 64) {
    r.id.clear();
    bad(std::string(what) + ": 'id' must be at most 64 characters");
  }
  id_out = r.id;
  if (const json* t = field(msg, "token"); t && !t->is_null()) {
    if (!t->is_string()) bad(std::string(what) + ": 'token' must be a string");
    r.token = t->get<std::string>();
  }
}

// {"type":"targets","id":…,"set":{…}|null}: the set's content is the daemon's to check.
CommandRequest parseTargets(const json& msg, std::string& id_out) {
  CommandRequest r;
  r.name = CommandName::SetTargets;
  parseIdAndToken(msg, r, id_out, "targets");
  const json* set = field(msg, "set");
  if (!set) bad("targets: 'set' is required (an object, or null to clear)");
  if (!set->is_null() && !set->is_object()) bad("targets: 'set' must be an object or null");
  if (set->is_object()) r.target_set_json = set->dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

CommandRequest parseCommand(const json& msg, std::string& id_out) {
  CommandRequest r;
  parseIdAndToken(msg, r, id_out, "command");
  const json* name = field(msg, "name");
  if (!name || !name->is_string()) bad("command: 'name' must be a string");
  const auto& n = name->get_ref<const std::string&>();
  static const json kEmpty = json::object();
  const json* args = field(msg, "args");
  if (args && args->is_null()) args = nullptr;
  if (args && !args->is_object()) bad("command: 'args' must be an object");
  const json& a = args ? *args : kEmpty;
  if (n == "pause") r.name = CommandName::Pause;
  else if (n == "resume") r.name = CommandName::Resume;
  else if (n == "seek") {
    r.name = CommandName::Seek;
    const json* p = field(a, "position_s");
    if (!p) bad("seek: 'args.position_s' is required");
    r.position_s = finiteNumber(*p, "seek: 'args.position_s'");
    if (r.position_s < 0.0) bad("seek: 'args.position_s' must be >= 0");
  } else if (n == "speed") {
    r.name = CommandName::Speed;
    const json* f = field(a, "factor");
    if (!f) bad("speed: 'args.factor' is required");
    r.factor = finiteNumber(*f, "speed: 'args.factor'");
    if (r.factor < 0.0 || r.factor > 100.0) bad("speed: 'args.factor' must be in [0, 100]");
  } else if (n == "record_start") {
    r.name = CommandName::RecordStart;
    if (const json* d = field(a, "dir"); d && !d->is_null()) {
      if (!d->is_string()) bad("record_start: 'args.dir' must be a string");
      r.dir = d->get<std::string>();
      if (r.dir.size() > 4096) bad("record_start: 'args.dir' is too long");
    }
  } else if (n == "record_stop") r.name = CommandName::RecordStop;
  else if (n == "capture_bind_pose") {
    r.name = CommandName::CaptureBindPose;
    if (const json* s = field(a, "samples"); s && !s->is_null()) {
      if (!s->is_number_integer()) bad("capture_bind_pose: 'args.samples' must be an integer");
      const auto k = s->get<std::int64_t>();
      if (k < 1 || k > 10000) bad("capture_bind_pose: 'args.samples' must be in [1, 10000]");
      r.samples = static_cast<int>(k);
    }
  } else if (n == "targets_start") r.name = CommandName::TargetsStart;
  else if (n == "targets_pause") r.name = CommandName::TargetsPause;
  else if (n == "targets_resume") r.name = CommandName::TargetsResume;
  else if (n == "targets_stop") r.name = CommandName::TargetsStop;
  else if (n == "template_start") {
    r.name = CommandName::TemplateStart;
    const json* f = field(a, "file");
    if (!f || !f->is_string() || f->get_ref<const std::string&>().empty())
      bad("template_start: 'args.file' must be a recording (relative to the recording folder)");
    r.file = f->get<std::string>();
    if (r.file.size() > 4096) bad("template_start: 'args.file' is too long");
    if (const json* l = field(a, "loop"); l && !l->is_null()) {
      if (!l->is_boolean()) bad("template_start: 'args.loop' must be true or false");
      r.loop = l->get<bool>();
    }
  } else if (n == "template_stop") r.name = CommandName::TemplateStop;
  else {
    throw Invalid{ErrorCode::UnknownType, "command: unknown name '" + n.substr(0, 32) +
                                              "' (expected pause, resume, seek, speed, record_start, "
                                              "record_stop, capture_bind_pose, targets_start, targets_pause, "
                                              "targets_resume, targets_stop, template_start, template_stop)"};
  }
  return r;
}

}  // namespace

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::BadJson: return "bad_json";
    case ErrorCode::BadMessage: return "bad_message";
    case ErrorCode::UnknownType: return "unknown_type";
    case ErrorCode::Unauthorized: return "unauthorized";
    case ErrorCode::RateLimited: return "rate_limited";
    case ErrorCode::Unavailable: return "unavailable";
  }
  return "bad_message";
}

const char* toString(CommandName name) {
  switch (name) {
    case CommandName::Pause: return "pause";
    case CommandName::Resume: return "resume";
    case CommandName::Seek: return "seek";
    case CommandName::Speed: return "speed";
    case CommandName::RecordStart: return "record_start";
    case CommandName::RecordStop: return "record_stop";
    case CommandName::CaptureBindPose: return "capture_bind_pose";
    case CommandName::SetTargets: return "targets";
    case CommandName::TargetsStart: return "targets_start";
    case CommandName::TargetsPause: return "targets_pause";
    case CommandName::TargetsResume: return "targets_resume";
    case CommandName::TargetsStop: return "targets_stop";
    case CommandName::TemplateStart: return "template_start";
    case CommandName::TemplateStop: return "template_stop";
  }
  return "pause";
}

ParseResult parseClientMessage(std::string_view text) {
  ParseResult result;
  // Depth-limited by nlohmann's recursive parser only; the hub caps messages at 64 KiB first.
  json msg = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (msg.is_discarded()) {
    result.error = {ErrorCode::BadJson, "message is not valid JSON", {}};
    return result;
  }
  if (!msg.is_object()) {
    result.error = {ErrorCode::BadMessage, "message must be a JSON object with a \"type\"", {}};
    return result;
  }
  const json* type = field(msg, "type");
  if (!type || !type->is_string()) {
    result.error = {ErrorCode::BadMessage, "message must have a string \"type\"", {}};
    return result;
  }
  const auto& t = type->get_ref<const std::string&>();
  std::string id;
  try {
    if (t == "subscribe") result.message = parseSubscribe(msg);
    else if (t == "ping") result.message = parsePing(msg);
    else if (t == "command") result.message = parseCommand(msg, id);
    else if (t == "targets") result.message = parseTargets(msg, id);
    else
      throw Invalid{ErrorCode::UnknownType,
                    "unknown message type '" + t.substr(0, 32) + "' (expected subscribe, ping, command, targets)"};
  } catch (const Invalid& e) {
    result.error = {e.code, e.message, id};
  }
  return result;
}

}  // namespace emalive::protocol
