#include "server/core/targets/target_set_json.hpp"

#include <cmath>
#include <cstdint>
#include <set>

#include <nlohmann/json.hpp>

namespace emalive::core {
namespace {

using nlohmann::json;

std::string shortDump(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

// Reads one JSON object's fields, naming them by their path in errors and refusing unknown ones.
class Fields {
 public:
  Fields(const json& obj, std::string path, const std::string& origin) : obj_(obj), path_(std::move(path)), origin_(origin) {
    if (!obj_.is_object()) fail(path_.empty() ? "(top level)" : path_, "a JSON object", obj_);
  }
  [[noreturn]] void fail(const std::string& field, const std::string& expected, const json& found) const {
    throw TargetSetError(origin_, field, expected, shortDump(found));
  }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json* get(const char* key) {
    known_.insert(key);
    auto it = obj_.find(key);
    return it == obj_.end() ? nullptr : &*it;
  }
  const json& require(const char* key, const std::string& what) {
    const json* v = get(key);
    if (!v) throw TargetSetError(origin_, at(key), what, "nothing (the field is required)");
    return *v;
  }
  std::string string(const char* key, bool required) {
    const json* v = required ? &require(key, "a string") : get(key);
    if (!v) return "";
    if (!v->is_string() || v->get<std::string>().empty()) fail(at(key), "a non-empty string", *v);
    return v->get<std::string>();
  }
  double number(const char* key, double fallback, double lo, double hi, const std::string& range) {
    const json* v = get(key);
    if (!v) return fallback;
    if (!v->is_number() || !(v->get<double>() >= lo && v->get<double>() <= hi)) fail(at(key), "a number " + range, *v);
    return v->get<double>();
  }
  Eigen::Vector3d vec3(const char* key) {
    const json& v = require(key, "[x, y, z] in mm");
    if (!v.is_array() || v.size() != 3) fail(at(key), "[x, y, z] in mm", v);
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) fail(at(key), "[x, y, z] of finite numbers", v);
      out[i] = v[i].get<double>();
    }
    return out;
  }
  void finish() const {
    for (auto it = obj_.begin(); it != obj_.end(); ++it)
      if (!known_.count(it.key())) fail(at(it.key()), "no such field (docs/biofeedback.md)", it.value());
  }
  const std::string& origin() const { return origin_; }

 private:
  const json& obj_;
  std::string path_;
  const std::string& origin_;
  std::set<std::string> known_;
};

std::vector<Eigen::Vector4d> readContour(Fields& f) {
  std::vector<Eigen::Vector4d> segs;
  const json* s = f.get("segments_mm");
  const json* p = f.get("points_mm");
  if ((s != nullptr) == (p != nullptr))
    throw TargetSetError(f.origin(), f.at("segments_mm"), "either segments_mm or points_mm", s ? "both" : "neither");
  const char* key = s ? "segments_mm" : "points_mm";
  const json& list = s ? *s : *p;
  const std::size_t width = s ? 4 : 2;
  if (!list.is_array() || list.size() < (s ? 1u : 2u))
    f.fail(f.at(key), s ? "an array of [x0, z0, x1, z1]" : "an array of at least two [x, z]", list);
  std::vector<Eigen::VectorXd> rows;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& r = list[i];
    const std::string where = f.at(key) + "[" + std::to_string(i) + "]";
    if (!r.is_array() || r.size() != width) f.fail(where, s ? "[x0, z0, x1, z1] in mm" : "[x, z] in mm", r);
    Eigen::VectorXd row(width);
    for (std::size_t k = 0; k < width; ++k) {
      if (!r[k].is_number() || !std::isfinite(r[k].get<double>())) f.fail(where, "finite numbers", r);
      row[static_cast<Eigen::Index>(k)] = r[k].get<double>();
    }
    rows.push_back(row);
  }
  if (s) {
    for (const auto& r : rows) segs.emplace_back(r[0], r[1], r[2], r[3]);
  } else {
    for (std::size_t i = 0; i + 1 < rows.size(); ++i) segs.emplace_back(rows[i][0], rows[i][1], rows[i + 1][0], rows[i + 1][1]);
  }
  return segs;
}

Target readTarget(const json& j, const std::string& path, const std::string& origin) {
  Fields f(j, path, origin);
  Target t;
  t.name = f.string("name", true);
  if (t.name.size() > 64) f.fail(f.at("name"), "at most 64 characters", j["name"]);
  const std::string shape = f.string("shape", false);
  if (shape.empty() || shape == "sphere") t.shape = TargetShape::Sphere;
  else if (shape == "path") t.shape = TargetShape::Path;
  else if (shape == "contour") t.shape = TargetShape::Contour;
  else f.fail(f.at("shape"), R"(one of "sphere", "path", "contour")", j["shape"]);
  t.sensor = f.string("sensor", t.shape != TargetShape::Contour);
  t.radius_mm = f.number("radius_mm", t.radius_mm, 1e-3, 1000, "in (0, 1000]");
  t.outer_mm = f.number("outer_mm", std::max(t.outer_mm, t.radius_mm), t.radius_mm, 1000, "in [radius_mm, 1000]");
  t.dwell_ms = f.number("dwell_ms", t.dwell_ms, 0, 600000, "in [0, 600000]");
  switch (t.shape) {
    case TargetShape::Sphere: t.center_mm = f.vec3("center_mm"); break;
    case TargetShape::Contour: t.contour_segments_mm = readContour(f); break;
    case TargetShape::Path: {
      Fields p(f.require("path", R"({"kind": "oscillate" | "recording", ...})"), f.at("path"), origin);
      const std::string kind = p.string("kind", true);
      if (kind == "oscillate") {
        OscillatingPath o;
        o.from_mm = p.vec3("from_mm");
        o.to_mm = p.vec3("to_mm");
        o.frequency_hz = p.number("frequency_hz", o.frequency_hz, 1e-3, 50, "in (0, 50] Hz");
        t.oscillate = o;
      } else if (kind == "recording") {
        TrajectoryPath r;
        r.file = p.string("file", true);
        r.file_sensor = p.string("sensor", false);
        if (r.file_sensor.empty()) r.file_sensor = t.sensor;
        if (const json* loop = p.get("loop")) {
          if (!loop->is_boolean()) p.fail(p.at("loop"), "true or false", *loop);
          r.loop = loop->get<bool>();
        }
        t.trajectory = r;
      } else {
        p.fail(p.at("kind"), R"(one of "oscillate", "recording")", kind);
      }
      p.finish();
      break;
    }
  }
  f.finish();
  return t;
}

TargetSequence readSequence(const json& j, const TargetSet& set, const std::string& origin) {
  Fields f(j, "sequence", origin);
  TargetSequence s;
  const json& order = f.require("order", "an array of target names");
  if (!order.is_array() || order.empty()) f.fail("sequence.order", "a non-empty array of target names", order);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string where = "sequence.order[" + std::to_string(i) + "]";
    if (!order[i].is_string()) f.fail(where, "a target name", order[i]);
    if (!set.find(order[i].get<std::string>())) f.fail(where, "the name of a target of the set", order[i]);
    s.order.push_back(order[i].get<std::string>());
  }
  if (const json* v = f.get("trials")) {
    if (!v->is_number_integer() || v->get<std::int64_t>() < 1 || v->get<std::int64_t>() > 1000)
      f.fail("sequence.trials", "an integer in [1, 1000]", *v);
    s.trials = static_cast<int>(v->get<std::int64_t>());
  }
  s.trial_s = f.number("trial_s", s.trial_s, 0.1, 3600, "in [0.1, 3600] s");
  s.rest_s = f.number("rest_s", s.rest_s, 0, 3600, "in [0, 3600] s");
  if (const json* v = f.get("interleave")) {
    if (!v->is_boolean()) f.fail("sequence.interleave", "true or false", *v);
    s.interleave = v->get<bool>();
  }
  f.finish();
  return s;
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json targetJson(const Target& t) {
  json j = {{"name", t.name}, {"shape", toString(t.shape)}, {"radius_mm", t.radius_mm}, {"outer_mm", t.outer_mm},
            {"dwell_ms", t.dwell_ms}};
  if (!t.sensor.empty()) j["sensor"] = t.sensor;
  if (t.shape == TargetShape::Sphere) j["center_mm"] = vec(t.center_mm);
  if (t.oscillate)
    j["path"] = {{"kind", "oscillate"}, {"from_mm", vec(t.oscillate->from_mm)}, {"to_mm", vec(t.oscillate->to_mm)},
                 {"frequency_hz", t.oscillate->frequency_hz}};
  if (t.trajectory)
    j["path"] = {{"kind", "recording"}, {"file", t.trajectory->file}, {"sensor", t.trajectory->file_sensor},
                 {"loop", t.trajectory->loop}};
  if (t.shape == TargetShape::Contour) {
    json segs = json::array();
    for (const auto& s : t.contour_segments_mm) segs.push_back({s[0], s[1], s[2], s[3]});
    j["segments_mm"] = segs;
  }
  return j;
}

}  // namespace

TargetSetError::TargetSetError(const std::string& origin, const std::string& field, const std::string& expected,
                               const std::string& found)
    : std::runtime_error(origin + ": " + field + ": expected " + expected + ", found " + found), field_(field) {}

const char* toString(TargetShape s) {
  switch (s) {
    case TargetShape::Sphere: return "sphere";
    case TargetShape::Path: return "path";
    case TargetShape::Contour: return "contour";
  }
  return "sphere";
}

TargetSet targetSetFromJson(const std::string& text, const std::string& origin) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw TargetSetError(origin, "(top level)", "valid JSON", "a syntax error");
  Fields f(j, "", origin);
  TargetSet set;
  const json& list = f.require("targets", "an array of targets");
  if (!list.is_array() || list.empty() || list.size() > 256) f.fail("targets", "an array of 1 to 256 targets", list);
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "targets[" + std::to_string(i) + "]";
    set.targets.push_back(readTarget(list[i], where, origin));
    if (!names.insert(set.targets.back().name).second)
      f.fail(where + ".name", "a name no other target has", list[i]["name"]);
  }
  if (const json* seq = f.get("sequence")) set.sequence = readSequence(*seq, set, origin);
  f.finish();
  return set;
}

std::string targetToJson(const Target& t) { return targetJson(t).dump(); }

std::string targetSetToJson(const TargetSet& set) {
  json j = {{"targets", json::array()}};
  for (const Target& t : set.targets) j["targets"].push_back(targetJson(t));
  if (set.sequence) {
    const TargetSequence& s = *set.sequence;
    j["sequence"] = {{"order", s.order}, {"trials", s.trials}, {"trial_s", s.trial_s}, {"rest_s", s.rest_s},
                     {"interleave", s.interleave}};
  }
  return j.dump();
}

}  // namespace emalive::core
