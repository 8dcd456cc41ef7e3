#include "server/core/solve/palate_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

#include "protocol/frame.hpp"
#include "server/core/sim/sensor_layout_json.hpp"

namespace emalive::core {

namespace {
using json = nlohmann::ordered_json;

std::string shown(const json& j) {
  std::string s = j.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

double number(const json& root, const std::string& source, const char* key, double fallback) {
  auto it = root.find(key);
  if (it == root.end()) return fallback;
  if (!it->is_number()) throw LayoutError(source, key, "a number", shown(*it));
  return it->get<double>();
}
}  // namespace

std::string palateToJson(const PalateFile& f) {
  json root;
  root["format"] = "emalive-palate";
  root["version"] = 1;
  root["frame"] = "head";
  root["convention"] = "right-handed; mm; x anterior, y left, z up";
  root["head_frame"] = f.head_frame;
  root["source"] = f.source;
  root["sensor"] = f.sensor;
  root["bin_mm"] = f.options.bin_mm;
  root["smooth_mm"] = f.options.smooth_mm;
  root["spacing_mm"] = f.options.spacing_mm;
  root["samples_used"] = f.contour.samples_used;
  root["samples_skipped"] = f.contour.samples_skipped;
  root["x_min_mm"] = f.contour.x_min_mm;
  root["x_max_mm"] = f.contour.x_max_mm;
  root["mean_abs_y_mm"] = f.contour.mean_abs_y_mm;
  root["length_mm"] = f.contour.length_mm;
  json pts = json::array();
  for (const auto& p : f.contour.points_mm) pts.push_back(json::array({p.x(), p.y(), p.z()}));
  root["points_mm"] = pts;
  return root.dump(2) + "\n";
}

PalateFile palateFromJson(const std::string& text, const std::string& source) {
  json root = parseJsonObject(text, source);
  if (!root.contains("format") || root["format"] != "emalive-palate")
    throw LayoutError(source, "format", "\"emalive-palate\"", root.contains("format") ? shown(root["format"]) : "nothing");
  PalateFile f;
  if (auto it = root.find("head_frame"); it != root.end() && it->is_string()) f.head_frame = it->get<std::string>();
  if (auto it = root.find("source"); it != root.end() && it->is_string()) f.source = it->get<std::string>();
  // The traced coil's channel: checked before the conversion to int (a fuzzed 1.4e12 was
  // undefined behaviour there).
  const double sensor = number(root, source, "sensor", 0);
  if (!(sensor >= 0 && sensor < protocol::kMaxSensors) || sensor != std::floor(sensor))
    throw LayoutError(source, "sensor", "a channel index 0.." + std::to_string(protocol::kMaxSensors - 1),
                      shown(root["sensor"]));
  f.sensor = static_cast<int>(sensor);
  f.options.bin_mm = number(root, source, "bin_mm", f.options.bin_mm);
  f.options.smooth_mm = number(root, source, "smooth_mm", f.options.smooth_mm);
  f.options.spacing_mm = number(root, source, "spacing_mm", f.options.spacing_mm);
  f.contour.x_min_mm = number(root, source, "x_min_mm", 0);
  f.contour.x_max_mm = number(root, source, "x_max_mm", 0);
  f.contour.length_mm = number(root, source, "length_mm", 0);
  auto it = root.find("points_mm");
  if (it == root.end()) throw LayoutError(source, "points_mm", "a value", "nothing (key missing)");
  if (!it->is_array() || it->size() < 2) throw LayoutError(source, "points_mm", "an array of >= 2 points", shown(*it));
  for (std::size_t i = 0; i < it->size(); ++i) {
    const json& p = (*it)[i];
    const std::string key = "points_mm[" + std::to_string(i) + "]";
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      throw LayoutError(source, key, "[x, y, z] numbers", shown(p));
    f.contour.points_mm.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return f;
}

}  // namespace emalive::core
