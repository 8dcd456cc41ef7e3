#include "server/core/sim/sensor_layout_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "server/core/model/orientation.hpp"

namespace emalive::core {

using json = nlohmann::ordered_json;

LayoutError::LayoutError(const std::string& source, const std::string& key,
                         const std::string& expected, const std::string& found)
    : std::runtime_error(source + ": " + key + ": expected " + expected + ", found " + found),
      key_(key) {}

namespace {

std::string shown(const json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

json parseJsonObject(const std::string& text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for number overflow
    throw LayoutError(source, "(document)", "JSON", std::string("a syntax error: ") + e.what());
  }
  if (!root.is_object()) throw LayoutError(source, "(document)", "a JSON object", shown(root));
  return root;
}

namespace {

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& found) const {
    throw LayoutError(source_, key, expected, found);
  }
  const json& member(const json& obj, const std::string& path, const char* name) const {
    auto it = obj.find(name);
    if (it == obj.end()) fail(path + name, "a value", "nothing (key missing)");
    return *it;
  }
  std::string string(const json& obj, const std::string& path, const char* name,
                     bool required = true) const {
    auto it = obj.find(name);
    if (it == obj.end()) {
      if (required) fail(path + name, "a string", "nothing (key missing)");
      return {};
    }
    if (!it->is_string()) fail(path + name, "a string", shown(*it));
    return it->get<std::string>();
  }
  Eigen::VectorXd numbers(const json& j, const std::string& key, int n) const {
    if (!j.is_array() || static_cast<int>(j.size()) != n)
      fail(key, "an array of " + std::to_string(n) + " numbers", shown(j));
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) {
      if (!j[i].is_number()) fail(key + "[" + std::to_string(i) + "]", "a number", shown(j[i]));
      v[i] = j[i].get<double>();
    }
    return v;
  }

  SensorLayout layout(const std::string& text) const {
    json root = parseJsonObject(text, source_);
    if (auto f = string(root, "", "format", false); !f.empty() && f != "emalive-sensor-layout")
      fail("format", "\"emalive-sensor-layout\"", "\"" + f + "\"");
    const std::string frame = string(root, "", "frame", false);
    if (!frame.empty() && frame != "autokal_mm" && frame != "device_mm")
      fail("frame", "\"autokal_mm\" or \"device_mm\"", "\"" + frame + "\"");
    SensorLayout l;
    if (!frame.empty()) l.frame = frame;
    l.name = string(root, "", "name", false);
    l.description = string(root, "", "description", false);
    const json& chans = member(root, "", "channels");
    if (!chans.is_array() || chans.empty()) fail("channels", "a non-empty array", shown(chans));
    for (std::size_t i = 0; i < chans.size(); ++i) {
      const std::string path = "channels[" + std::to_string(i) + "].";
      const json& c = chans[i];
      if (!c.is_object()) fail(path.substr(0, path.size() - 1), "an object", shown(c));
      if (auto it = c.find("channel"); it != c.end()) {
        if (!it->is_number_integer() || it->get<long long>() != static_cast<long long>(i + 1))
          fail(path + "channel", std::to_string(i + 1) + " (channels count 1, 2, ... in order)",
               shown(*it));
      }
      SensorSpec s;
      s.name = string(c, path, "name");
      const std::string role = string(c, path, "role");
      auto r = roleFromName(role);
      if (!r) fail(path + "role", "one of " + roleNames(), "\"" + role + "\"");
      s.role = *r;
      s.rest_pos_mm = numbers(member(c, path, "rest_position_mm"), path + "rest_position_mm", 3);
      if (auto it = c.find("rest_axis"); it != c.end()) {
        Eigen::Vector3d a = numbers(*it, path + "rest_axis", 3);
        if (!(a.norm() > 1e-9)) fail(path + "rest_axis", "a non-zero vector", shown(*it));
        // Unit axes are kept bit for bit (a written layout reads back identically).
        const double n = a.norm();
        s.rest_axis = std::abs(n - 1.0) < 1e-12 ? a : Eigen::Vector3d(a / n);
      } else if (auto it2 = c.find("rest_angles_deg"); it2 != c.end()) {
        Eigen::VectorXd a = numbers(*it2, path + "rest_angles_deg", 2);
        s.rest_axis = axisFromAngles_deg(a[0], a[1]);
      } else {
        fail(path + "rest_axis", "a value (or rest_angles_deg)", "nothing (key missing)");
      }
      if (!s.rest_pos_mm.allFinite()) fail(path + "rest_position_mm", "finite numbers", "NaN/Inf");
      if (auto it = c.find("dof"); it != c.end()) {
        if (!it->is_number_integer() || (it->get<long long>() != 5 && it->get<long long>() != 6))
          fail(path + "dof", "5 or 6", shown(*it));
        s.dof = static_cast<int>(it->get<long long>());
      }
      if (auto it = c.find("coil_axis"); it != c.end()) {
        const std::string a = it->is_string() ? it->get<std::string>() : std::string();
        if (a != "x" && a != "y" && a != "z") fail(path + "coil_axis", "\"x\", \"y\" or \"z\"", shown(*it));
        s.coil_axis = a[0] - 'x';
      }
      l.channels.push_back(s);
    }
    return l;
  }

 private:
  std::string source_;
};

}  // namespace

std::string layoutToJson(const SensorLayout& layout) {
  // One line per channel keeps the file readable and diffable.
  json head;
  head["format"] = "emalive-sensor-layout";
  head["version"] = 1;
  head["name"] = layout.name;
  head["description"] = layout.description;
  head["frame"] = layout.frame;
  std::string out = "{\n";
  for (auto it = head.begin(); it != head.end(); ++it)
    out += "  " + json(it.key()).dump() + ": " + it.value().dump() + ",\n";
  out += "  \"channels\": [\n";
  for (int c = 0; c < layout.channelCount(); ++c) {
    const SensorSpec& s = layout.channels[c];
    json j;
    j["channel"] = c + 1;
    j["name"] = s.name;
    j["role"] = roleName(s.role);
    j["rest_position_mm"] = vec(s.rest_pos_mm);
    j["rest_axis"] = vec(s.rest_axis);
    if (s.dof != 5) j["dof"] = s.dof;
    if (s.coil_axis != 2) j["coil_axis"] = std::string(1, static_cast<char>('x' + s.coil_axis));
    out += "    " + j.dump() + (c + 1 < layout.channelCount() ? ",\n" : "\n");
  }
  out += "  ]\n}\n";
  return out;
}

SensorLayout layoutFromJson(const std::string& text, const std::string& source) {
  return Parser(source).layout(text);
}

}  // namespace emalive::core
