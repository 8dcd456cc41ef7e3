#include "server/daemon/daemon_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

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
  void number(const char* key, double& out, double lo, double hi) {
    seen(key, [&](const json& v) {
      if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
        fail(keyPath(key), "a number in [" + fmt(lo) + ", " + fmt(hi) + "]", v);
      out = v.get<double>();
    });
  }
  template <typename Int>
  void integer(const char* key, Int& out, std::int64_t lo, std::int64_t hi) {
    seen(key, [&](const json& v) {
      if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi)
        fail(keyPath(key), "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
      out = static_cast<Int>(v.get<std::int64_t>());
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
  static std::string fmt(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }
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

void oneOf(const std::string& file, const std::string& key, const std::string& value,
           std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return;
    list += std::string(list.empty() ? "" : ", ") + "\"" + a + "\"";
  }
  throw FormatError::inFile(file, "key '" + key + "': one of " + list, "\"" + value + "\"");
}

}  // namespace

bool isLoopbackAddress(const std::string& a) {
  return a == "localhost" || a == "::1" || a.rfind("127.", 0) == 0;
}

void validateDaemonConfig(const DaemonConfig& c, const std::string& file) {
  if (c.source.empty()) throw FormatError::inFile(file, "key 'source': a source URI", "\"\"");
  if (c.bind.empty()) throw FormatError::inFile(file, "key 'http.bind': an IP address", "\"\"");
  oneOf(file, "pipeline.coordinates", c.coordinates, {"head", "autokal"});
  if (!c.palate.empty() && c.coordinates != "head")
    throw FormatError::inFile(file, "key 'pipeline.palate' only with pipeline.coordinates \"head\"",
                              "coordinates \"" + c.coordinates + "\"");
  if (!c.head_frame.empty() && c.coordinates != "head")
    throw FormatError::inFile(file, "key 'pipeline.head_frame' only with pipeline.coordinates \"head\"",
                              "coordinates \"" + c.coordinates + "\"");
  oneOf(file, "solver.polarity", c.polarity, {"new", "old"});
  // rig: "demo", "" or a rig file (checked when the daemon loads it, naming the file).
  if (!c.viewer_token.empty() && c.viewer_token.size() < 16)
    throw FormatError::inFile(file, "key 'security.viewer_token': at least 16 characters", "a shorter token");
  if (!c.control_token.empty() && c.control_token.size() < 16)
    throw FormatError::inFile(file, "key 'security.control_token': at least 16 characters", "a shorter token");
  if (c.pong_timeout_s < c.ping_interval_s)
    throw FormatError::inFile(file, "key 'limits.pong_timeout_s': at least limits.ping_interval_s",
                              std::to_string(c.pong_timeout_s));
}

DaemonConfig parseDaemonConfig(const json& j, const std::string& file) {
  DaemonConfig c;
  ObjectReader top(j, "", file);
  top.string("source", c.source);
  top.string("layout", c.layout);
  top.object("http", [&](ObjectReader& r) {
    r.string("bind", c.bind);
    r.integer("port", c.port, 0, 65535);
    r.string("web_root", c.web_root);
    r.strings("allowed_origins", c.allowed_origins);
  });
  top.object("security", [&](ObjectReader& r) {
    r.string("viewer_token", c.viewer_token);
    r.string("control_token", c.control_token);
  });
  top.object("limits", [&](ObjectReader& r) {
    r.integer("max_clients", c.max_clients, 1, 100000);
    r.integer("max_message_bytes", c.max_message_bytes, 1024, 16 << 20);
    r.number("messages_per_s", c.messages_per_s, 1, 100000);
    r.number("message_burst", c.message_burst, 1, 100000);
    r.integer("client_buffer_bytes", c.client_buffer_bytes, 1024, 1 << 30);
    r.number("slow_client_close_s", c.slow_client_close_s, 0.1, 3600);
    r.number("ping_interval_s", c.ping_interval_s, 0.1, 3600);
    r.number("pong_timeout_s", c.pong_timeout_s, 0.1, 3600);
  });
  top.object("pipeline", [&](ObjectReader& r) {
    r.integer("queue_frames", c.queue_frames, 2, 1 << 20);
    r.integer("realtime_priority", c.realtime_priority, 0, 99);
    r.integer("debug_processing_delay_us", c.debug_processing_delay_us, 0, 1000000);
    r.string("coordinates", c.coordinates);
    r.string("head_frame", c.head_frame);
    r.string("palate", c.palate);
  });
  top.object("solver", [&](ObjectReader& r) {
    r.string("polarity", c.polarity);
  });
  top.object("recording", [&](ObjectReader& r) {
    r.string("dir", c.recording_dir);
    r.boolean("start", c.recording_start);
    r.integer("sync_interval_ms", c.recording_sync_interval_ms, 10, 600000);
  });
  top.object("health", [&](ObjectReader& r) {
    r.number("max_frame_age_s", c.health_max_frame_age_s, 0.1, 3600);
    r.number("max_solver_failure_rate", c.health_max_solver_failure_rate, 0, 1);
  });
  top.object("stream", [&](ObjectReader& r) { r.integer("mesh_keyframe_interval", c.mesh_keyframe_interval, 1, 10000); });
  top.string("rig", c.rig);
  top.finish();
  validateDaemonConfig(c, file);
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
  return {{"source", c.source},
          {"layout", c.layout},
          {"http", {{"bind", c.bind}, {"port", c.port}, {"web_root", c.web_root}, {"allowed_origins", c.allowed_origins}}},
          {"security", {{"viewer_token", c.viewer_token}, {"control_token", c.control_token}}},
          {"limits",
           {{"max_clients", c.max_clients},
            {"max_message_bytes", c.max_message_bytes},
            {"messages_per_s", c.messages_per_s},
            {"message_burst", c.message_burst},
            {"client_buffer_bytes", c.client_buffer_bytes},
            {"slow_client_close_s", c.slow_client_close_s},
            {"ping_interval_s", c.ping_interval_s},
            {"pong_timeout_s", c.pong_timeout_s}}},
          {"pipeline", {{"queue_frames", c.queue_frames}, {"realtime_priority", c.realtime_priority}, {"debug_processing_delay_us", c.debug_processing_delay_us}, {"coordinates", c.coordinates}, {"head_frame", c.head_frame}, {"palate", c.palate}}},
          {"solver", {{"polarity", c.polarity}}},
          {"recording", {{"dir", c.recording_dir}, {"start", c.recording_start}, {"sync_interval_ms", c.recording_sync_interval_ms}}},
          {"health", {{"max_frame_age_s", c.health_max_frame_age_s}, {"max_solver_failure_rate", c.health_max_solver_failure_rate}}},
          {"stream", {{"mesh_keyframe_interval", c.mesh_keyframe_interval}}},
          {"rig", c.rig}};
}

std::filesystem::path resolveWebRoot(const DaemonConfig& c) {
  if (!c.web_root.empty()) return c.web_root;
  return defaultWebRoot();
}

}  // namespace emalive::server
