#include "server/core/solve/head_frame_json.hpp"

#include <nlohmann/json.hpp>

#include "server/core/sim/sensor_layout_json.hpp"

namespace emalive::core {

using json = nlohmann::ordered_json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

std::string shown(const json& j) {
  std::string s = j.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

Eigen::Vector3d vec3(const json& j, const std::string& source, const std::string& key) {
  if (!j.is_array() || j.size() != 3) throw LayoutError(source, key, "an array of 3 numbers", shown(j));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw LayoutError(source, key + "[" + std::to_string(i) + "]", "a number", shown(j[i]));
    v[i] = j[i].get<double>();
  }
  return v;
}

const json& need(const json& obj, const std::string& source, const std::string& path, const char* name) {
  auto it = obj.find(name);
  if (it == obj.end()) throw LayoutError(source, path + name, "a value", "nothing (key missing)");
  return *it;
}

std::string str(const json& obj, const std::string& source, const std::string& path, const char* name) {
  auto it = obj.find(name);
  if (it == obj.end()) return {};
  if (!it->is_string()) throw LayoutError(source, path + name, "a string", shown(*it));
  return it->get<std::string>();
}

}  // namespace

std::string headFrameToJson(const HeadFrame& f, const std::string& quality_json) {
  json root;
  root["format"] = "emalive-head-frame";
  root["version"] = 1;
  root["convention"] = "right-handed; mm; x anterior, y left, z up";
  root["definition"] = f.definition;
  root["origin"] = f.origin;
  root["source"] = f.source;
  root["direction_weight_mm2"] = f.direction_weight_mm2;
  json refs = json::array();
  for (const auto& r : f.references) {
    json j;
    j["channel"] = r.channel + 1;
    j["name"] = r.name;
    j["role"] = roleName(r.role);
    j["position_mm"] = vec(r.pos_mm);
    j["axis"] = vec(r.axis);
    j["weight"] = r.weight;
    refs.push_back(j);
  }
  root["references"] = refs;
  json lm = json::object();
  for (const auto& [name, p] : f.landmarks_mm) lm[name] = vec(p);
  root["landmarks_mm"] = lm;
  if (!quality_json.empty()) root["quality"] = json::parse(quality_json);
  return root.dump(2) + "\n";
}

HeadFrame headFrameFromJson(const std::string& text, const std::string& source) {
  json root = parseJsonObject(text, source);
  if (str(root, source, "", "format") != "emalive-head-frame")
    throw LayoutError(source, "format", "\"emalive-head-frame\"", root.contains("format") ? shown(root["format"]) : "nothing");
  HeadFrame f;
  f.definition = str(root, source, "", "definition");
  f.origin = str(root, source, "", "origin");
  f.source = str(root, source, "", "source");
  if (auto it = root.find("direction_weight_mm2"); it != root.end()) {
    if (!it->is_number() || it->get<double>() < 0)
      throw LayoutError(source, "direction_weight_mm2", "a number >= 0", shown(*it));
    f.direction_weight_mm2 = it->get<double>();
  }
  const json& refs = need(root, source, "", "references");
  if (!refs.is_array() || refs.empty()) throw LayoutError(source, "references", "a non-empty array", shown(refs));
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const std::string path = "references[" + std::to_string(i) + "].";
    const json& j = refs[i];
    if (!j.is_object()) throw LayoutError(source, path.substr(0, path.size() - 1), "an object", shown(j));
    HeadReferenceCoil r;
    const json& ch = need(j, source, path, "channel");
    if (!ch.is_number_integer() || ch.get<long long>() < 1 || ch.get<long long>() > 32)
      throw LayoutError(source, path + "channel", "a channel number 1..32", shown(ch));
    r.channel = static_cast<int>(ch.get<long long>()) - 1;
    r.name = str(j, source, path, "name");
    if (auto role = str(j, source, path, "role"); !role.empty()) {
      auto rr = roleFromName(role);
      if (!rr) throw LayoutError(source, path + "role", "one of " + roleNames(), "\"" + role + "\"");
      r.role = *rr;
    }
    r.pos_mm = vec3(need(j, source, path, "position_mm"), source, path + "position_mm");
    const Eigen::Vector3d a = vec3(need(j, source, path, "axis"), source, path + "axis");
    if (!(a.norm() > 1e-9)) throw LayoutError(source, path + "axis", "a non-zero vector", shown(j["axis"]));
    r.axis = a.normalized();
    if (auto it = j.find("weight"); it != j.end()) {
      if (!it->is_number() || !(it->get<double>() > 0)) throw LayoutError(source, path + "weight", "a number > 0", shown(*it));
      r.weight = it->get<double>();
    }
    f.references.push_back(r);
  }
  if (auto it = root.find("landmarks_mm"); it != root.end()) {
    if (!it->is_object()) throw LayoutError(source, "landmarks_mm", "an object", shown(*it));
    for (auto& [k, v] : it->items()) f.landmarks_mm.emplace_back(k, vec3(v, source, "landmarks_mm." + k));
  }
  return f;
}

}  // namespace emalive::core
