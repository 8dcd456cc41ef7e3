#include "server/daemon/daemon_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "protocol/config_check.hpp"
#include "protocol/format_error.hpp"
#include "server/daemon/data_folders.hpp"
#include "protocol/read_file.hpp"


namespace emalive::server {
namespace {

using nlohmann::json;
using protocol::FormatError;

// Walks one JSON object, applying a reader per known key and rejecting unknown ones.
class ObjectReader {
 public:
  ObjectReader(const json& obj, std::string path, const std::string& file)
      : obj_(obj), path_(std::move(path)), file_(file) {
    if (!obj_.is_object()) fail(path_.empty() ? "(top level)" : path_, "a JSON object", obj_);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const json& found) const {
    std::string f = found.dump(-1, ' ', false, json::error_handler_t::replace);
    if (f.size() > 60) f = f.substr(0, 57) + "...";
    throw FormatError::inFile(file_, "key '" + key + "': " + expected, f);
  }

  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  void string(const char* key, std::string& out) {
    seen(key, [&](const json& v) {
      if (!v.is_string()) fail(keyPath(key), "a string", v);
      out = v.get<std::string>();
    });
  }
  void boolean(const char* key, bool& out) {
    seen(key, [&](const json& v) {
      if (!v.is_boolean()) fail(keyPath(key), "true or false", v);
      out = v.get<bool>();
    });
  }
  // The type only; ranges are each part's validate() (so flags get the same checks).
  void number(const char* key, double& out) {
    seen(key, [&](const json& v) {
      if (!v.is_number()) fail(keyPath(key), "a number", v);
      out = v.get<double>();
    });
  }
  // An integer that fits Int; ranges as for number().
  template <typename Int>
  void integer(const char* key, Int& out) {
    seen(key, [&](const json& v) {
      const bool fits = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<Int>::max())
                            : v.is_number_integer() && v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<Int>::min()) &&
                                  (std::numeric_limits<Int>::max() >= std::numeric_limits<std::int64_t>::max() ||
                                   v.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<Int>::max()));
      if (!fits)
        fail(keyPath(key), "an integer in [" + std::to_string(std::numeric_limits<Int>::min()) + ", " +
                               std::to_string(std::numeric_limits<Int>::max()) + "]", v);
      out = v.is_number_unsigned() ? static_cast<Int>(v.get<std::uint64_t>()) : static_cast<Int>(v.get<std::int64_t>());
    });
  }
  // A string that names one of `names` (its spelling in the file) -> the matching value.
  template <typename Enum>
  void choice(const char* key, Enum& out, std::initializer_list<std::pair<const char*, Enum>> names) {
    seen(key, [&](const json& v) {
      std::string list;
      for (const auto& [name, value] : names) {
        if (v.is_string() && v.get<std::string>() == name) {
          out = value;
          return;
        }
        list += std::string(list.empty() ? "" : ", ") + "\"" + name + "\"";
      }
      fail(keyPath(key), "one of " + list, v);
    });
  }
  void strings(const char* key, std::vector<std::string>& out) {
    seen(key, [&](const json& v) {
      if (!v.is_array()) fail(keyPath(key), "an array of strings", v);
      out.clear();
      for (const json& s : v) {
        if (!s.is_string()) fail(keyPath(key), "an array of strings", v);
        out.push_back(s.get<std::string>());
      }
    });
  }
  void object(const char* key, const std::function<void(ObjectReader&)>& body) {
    seen(key, [&](const json& v) {
      ObjectReader sub(v, keyPath(key), file_);
      body(sub);
      sub.finish();
    });
  }
  // Rejects the keys no reader asked for.
  void finish() const {
    for (auto it = obj_.begin(); it != obj_.end(); ++it)
      if (!known_.count(it.key()))
        throw FormatError::inFile(file_, "only known keys (see docs/configuration.md)",
                                  "unknown key '" + keyPath(it.key()) + "'");
  }

 private:
  void seen(const char* key, const std::function<void(const json&)>& read) {
    known_[key] = true;
    auto it = obj_.find(key);
    if (it != obj_.end()) read(*it);
  }

  const json& obj_;
  std::string path_;
  const std::string& file_;
  std::map<std::string, bool> known_;
};

}  // namespace

bool isLoopbackAddress(const std::string& a) {
  return a == "localhost" || a == "::1" || a.rfind("127.", 0) == 0;
}

const char* toString(Coordinates c) { return c == Coordinates::Head ? "head" : "autokal"; }

void HttpConfig::validate(const std::string& file) const {
  if (bind.empty()) throw FormatError::inFile(file, "key 'http.bind': an IP address", "\"\"");
}

void PipelineConfig::validate(const std::string& file) const {
  protocol::requireIntegerInRange(file, "pipeline.queue_frames", static_cast<std::int64_t>(queue_frames), 2, 1 << 20);
  protocol::requireIntegerInRange(file, "pipeline.realtime_priority", realtime_priority, 0, 99);
  protocol::requireIntegerInRange(file, "pipeline.debug_processing_delay_us", debug_processing_delay_us, 0, 1000000);
  // A palate or a biteplate head frame is in head coordinates: meaningless as solved.
  if (!palate.empty() && coordinates != Coordinates::Head)
    throw FormatError::inFile(file, "key 'pipeline.palate' only with pipeline.coordinates \"head\"",
                              std::string("coordinates \"") + toString(coordinates) + "\"");
  if (!head_frame.empty() && coordinates != Coordinates::Head)
    throw FormatError::inFile(file, "key 'pipeline.head_frame' only with pipeline.coordinates \"head\"",
                              std::string("coordinates \"") + toString(coordinates) + "\"");
}

void RecorderConfig::validate(const std::string& file) const {
  if (dir.empty()) throw FormatError::inFile(file, "key 'recording.dir': a folder", "\"\"");
  protocol::requireIntegerInRange(file, "recording.sync_interval_ms", sync_interval_ms, 10, 600000);
}

void StreamConfig::validate(const std::string& file) const {
  protocol::requireIntegerInRange(file, "stream.mesh_keyframe_interval", mesh_keyframe_interval, 1, 10000);
}

void DaemonConfig::validate(const std::string& file) const {
  if (source.empty()) throw FormatError::inFile(file, "key 'source': a source URI", "\"\"");
  // rig: "demo", "" or a rig file (checked when the daemon loads it, naming the file).
  http.validate(file);
  security.validate(file);
  limits.validate(file);
  pipeline.validate(file);
  recording.validate(file);
  health.validate(file);
  stream.validate(file);
}

DaemonConfig parseDaemonConfig(const json& j, const std::string& file) {
  DaemonConfig c;
  ObjectReader top(j, "", file);
  top.string("source", c.source);
  top.string("layout", c.layout);
  top.object("http", [&](ObjectReader& r) {
    r.string("bind", c.http.bind);
    r.integer("port", c.http.port);
    r.string("web_root", c.http.web_root);
    r.strings("allowed_origins", c.http.allowed_origins);
  });
  top.object("security", [&](ObjectReader& r) {
    r.string("viewer_token", c.security.viewer_token);
    r.string("control_token", c.security.control_token);
  });
  top.object("limits", [&](ObjectReader& r) {
    ClientLimits& l = c.limits;
    r.integer("max_clients", l.max_clients);
    r.integer("max_message_bytes", l.max_message_bytes);
    r.number("messages_per_s", l.messages_per_s);
    r.number("message_burst", l.message_burst);
    r.integer("client_buffer_bytes", l.client_buffer_bytes);
    r.number("slow_client_close_s", l.slow_client_close_s);
    r.number("ping_interval_s", l.ping_interval_s);
    r.number("pong_timeout_s", l.pong_timeout_s);
  });
  top.object("pipeline", [&](ObjectReader& r) {
    PipelineConfig& p = c.pipeline;
    r.integer("queue_frames", p.queue_frames);
    r.integer("realtime_priority", p.realtime_priority);
    r.integer("debug_processing_delay_us", p.debug_processing_delay_us);
    r.choice("coordinates", p.coordinates, {{"head", Coordinates::Head}, {"autokal", Coordinates::Autokal}});
    r.string("head_frame", p.head_frame);
    r.string("palate", p.palate);
  });
  top.object("solver", [&](ObjectReader& r) {
    r.choice("polarity", c.solver.polarity, {{"new", core::T6Polarity::New}, {"old", core::T6Polarity::Old}});
  });
  top.object("recording", [&](ObjectReader& r) {
    r.string("dir", c.recording.dir);
    r.boolean("start", c.recording.start);
    r.integer("sync_interval_ms", c.recording.sync_interval_ms);
  });
  top.object("health", [&](ObjectReader& r) {
    r.number("max_frame_age_s", c.health.max_frame_age_s);
    r.number("max_solver_failure_rate", c.health.max_solver_failure_rate);
  });
  top.object("stream", [&](ObjectReader& r) { r.integer("mesh_keyframe_interval", c.stream.mesh_keyframe_interval); });
  top.string("rig", c.rig);
  top.string("targets", c.targets);
  top.finish();
  c.validate(file);
  return c;
}

DaemonConfig loadDaemonConfig(const std::filesystem::path& path) {
  const std::string text = protocol::readWholeFile(path.string(), "a readable JSON file");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based; report the line too.
    const std::size_t at = std::min<std::size_t>(e.byte ? e.byte - 1 : 0, text.size());
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw FormatError::atLine(path.string(), static_cast<std::uint64_t>(line), "valid JSON",
                              std::string(e.what()).substr(0, 160));
  } catch (const json::exception& e) {  // out_of_range: a number too large for a double
    throw FormatError::inFile(path.string(), "valid JSON", std::string(e.what()).substr(0, 160));
  }
  return parseDaemonConfig(j, path.string());
}

json toJson(const DaemonConfig& c) {
  const ClientLimits& l = c.limits;
  const PipelineConfig& p = c.pipeline;
  return {{"source", c.source},
          {"layout", c.layout},
          {"http", {{"bind", c.http.bind}, {"port", c.http.port}, {"web_root", c.http.web_root}, {"allowed_origins", c.http.allowed_origins}}},
          {"security", {{"viewer_token", c.security.viewer_token}, {"control_token", c.security.control_token}}},
          {"limits",
           {{"max_clients", l.max_clients},
            {"max_message_bytes", l.max_message_bytes},
            {"messages_per_s", l.messages_per_s},
            {"message_burst", l.message_burst},
            {"client_buffer_bytes", l.client_buffer_bytes},
            {"slow_client_close_s", l.slow_client_close_s},
            {"ping_interval_s", l.ping_interval_s},
            {"pong_timeout_s", l.pong_timeout_s}}},
          {"pipeline",
           {{"queue_frames", p.queue_frames},
            {"realtime_priority", p.realtime_priority},
            {"debug_processing_delay_us", p.debug_processing_delay_us},
            {"coordinates", toString(p.coordinates)},
            {"head_frame", p.head_frame},
            {"palate", p.palate}}},
          {"solver", {{"polarity", c.solver.polarity == core::T6Polarity::Old ? "old" : "new"}}},
          {"recording", {{"dir", c.recording.dir}, {"start", c.recording.start}, {"sync_interval_ms", c.recording.sync_interval_ms}}},
          {"health", {{"max_frame_age_s", c.health.max_frame_age_s}, {"max_solver_failure_rate", c.health.max_solver_failure_rate}}},
          {"stream", {{"mesh_keyframe_interval", c.stream.mesh_keyframe_interval}}},
          {"rig", c.rig},
          {"targets", c.targets}};
}

std::filesystem::path resolveWebRoot(const DaemonConfig& c) {
  if (!c.http.web_root.empty()) return c.http.web_root;
  return defaultWebRoot();
}

}  // namespace emalive::server
