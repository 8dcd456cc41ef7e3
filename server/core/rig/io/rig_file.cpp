#include "server/core/rig/io/rig_file.hpp"

#include "protocol/format_error.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "server/core/rig/rig_error.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

namespace emalive::core::rig::io {

using protocol::FormatError;
using Json = nlohmann::json;
using OJson = nlohmann::ordered_json;

namespace {

class Parser {
 public:
  explicit Parser(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& path, const std::string& expected,
                         const Json* found) const {
    std::string f;
    if (found) {
      f = found->dump();
      if (f.size() > 60) f = f.substr(0, 57) + "...";
    }
    throw FormatError::inFile(file_, path + ": " + expected, f);
  }

  void onlyKeys(const Json& obj, const std::string& path, std::set<std::string> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (!allowed.count(it.key()))
        fail(join(path, it.key()), "a known key (one of " + list(allowed) + ")", nullptr);
  }
  const Json& object(const Json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "an object", &j);
    return j;
  }
  const Json* optional(const Json& obj, const std::string& key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const Json& required(const Json& obj, const std::string& path, const std::string& key) const {
    const Json* j = optional(obj, key);
    if (!j) fail(join(path, key), "a value (required key missing)", nullptr);
    return *j;
  }
  double number(const Json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "a number", &j);
    return j.get<double>();
  }
  int integer(const Json& j, const std::string& path, int lo, int hi) const {
    if (!j.is_number_integer() && !(j.is_number_float() && j.get<double>() == std::floor(j.get<double>())))
      fail(path, "an integer", &j);
    const double v = j.get<double>();
    if (v < lo || v > hi)
      fail(path, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi), &j);
    return static_cast<int>(v);
  }
  std::string string(const Json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "a string", &j);
    return j.get<std::string>();
  }
  bool boolean(const Json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "true or false", &j);
    return j.get<bool>();
  }
  Eigen::Vector3d vec3(const Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "an array [x, y, z]", &j);
    return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
  }
  std::vector<int> indices(const Json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "an array of indices", &j);
    std::vector<int> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(integer(j[i], path + "[" + std::to_string(i) + "]", 0, 1 << 20));
    return out;
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string list(const std::set<std::string>& s) {
    std::string r;
    for (const auto& k : s) r += (r.empty() ? "" : ", ") + k;
    return r;
  }

 private:
  const std::string& file_;
};

// "meshes": the tongue (required), maxilla and mandible file names.
void parseMeshes(const Parser& p, const Json& root, RigFile& out) {
  const Json& meshes = p.object(p.required(root, "", "meshes"), "meshes");
  p.onlyKeys(meshes, "meshes", {"tongue", "maxilla", "mandible"});
  out.tongue_mesh = p.string(p.required(meshes, "meshes", "tongue"), "meshes.tongue");
  if (const Json* j = p.optional(meshes, "maxilla")) out.maxilla_mesh = p.string(*j, "meshes.maxilla");
  if (const Json* j = p.optional(meshes, "mandible")) out.mandible_mesh = p.string(*j, "meshes.mandible");
}

// "curve": the NURBS control polygon (docs/rig-file.md).
void parseCurve(const Parser& p, const Json& root, RigDescription& d) {
  const Json& curve = p.object(p.required(root, "", "curve"), "curve");
  p.onlyKeys(curve, "curve", {"order", "resolution", "points", "jaw_carried"});
  d.curve.order = p.integer(p.required(curve, "curve", "order"), "curve.order", 2, 8);
  if (const Json* j = p.optional(curve, "resolution"))
    d.curve.resolution = p.integer(*j, "curve.resolution", 1, 1024);
  const Json& pts = p.required(curve, "curve", "points");
  if (!pts.is_array()) p.fail("curve.points", "an array of [x, y, z] or [x, y, z, w]", &pts);
  bool any_weight = false;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::string at = "curve.points[" + std::to_string(i) + "]";
    const Json& q = pts[i];
    if (!q.is_array() || (q.size() != 3 && q.size() != 4))
      p.fail(at, "[x, y, z] or [x, y, z, w]", &q);
    d.curve.points_mm.push_back({p.number(q[0], at + "[0]"), p.number(q[1], at + "[1]"),
                                 p.number(q[2], at + "[2]")});
    d.curve.weights.push_back(q.size() == 4 ? p.number(q[3], at + "[3]") : 1.0);
    any_weight = any_weight || q.size() == 4;
  }
  if (!any_weight) d.curve.weights.clear();
  if (const Json* j = p.optional(curve, "jaw_carried"))
    d.curve.jaw_carried = p.indices(*j, "curve.jaw_carried");
}

// "hooks": which coil pulls which control points, and how strongly.
void parseHooks(const Parser& p, const Json& root, RigDescription& d) {
  const Json& hooks = p.required(root, "", "hooks");
  if (!hooks.is_array()) p.fail("hooks", "an array of hooks", &hooks);
  for (std::size_t i = 0; i < hooks.size(); ++i) {
    const std::string at = "hooks[" + std::to_string(i) + "]";
    const Json& h = p.object(hooks[i], at);
    p.onlyKeys(h, at, {"sensor", "points", "strength", "falloff", "radius_mm"});
    HookDescription hd;
    hd.sensor = p.string(p.required(h, at, "sensor"), at + ".sensor");
    hd.points = p.indices(p.required(h, at, "points"), at + ".points");
    if (const Json* j = p.optional(h, "strength")) hd.strength = p.number(*j, at + ".strength");
    if (const Json* j = p.optional(h, "falloff")) {
      auto f = falloffShapeFromName(p.string(*j, at + ".falloff"));
      if (!f)
        p.fail(at + ".falloff",
               "none, constant, linear, smooth, sharp, root, sphere or inverse_square", j);
      hd.falloff = *f;
    }
    if (const Json* j = p.optional(h, "radius_mm")) hd.radius_mm = p.number(*j, at + ".radius_mm");
    d.hooks.push_back(hd);
  }
}

// "chain": the spline IK bone chain.
void parseChain(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* cj = p.optional(root, "chain")) {
    const Json& c = p.object(*cj, "chain");
    p.onlyKeys(c, "chain", {"bones", "stretch", "xz_scale", "bulge", "even_divisions", "joints"});
    if (const Json* j = p.optional(c, "bones")) d.chain.bone_count = p.integer(*j, "chain.bones", 1, 256);
    if (const Json* j = p.optional(c, "stretch")) {
      auto m = stretchModeFromName(p.string(*j, "chain.stretch"));
      if (!m) p.fail("chain.stretch", "fit_curve or keep_length", j);
      d.chain.stretch = *m;
    }
    if (const Json* j = p.optional(c, "xz_scale")) {
      auto m = xzScaleModeFromName(p.string(*j, "chain.xz_scale"));
      if (!m) p.fail("chain.xz_scale", "none, original, inverse or volume_preserving", j);
      d.chain.xz_scale = *m;
    }
    if (const Json* j = p.optional(c, "bulge")) d.chain.bulge = p.number(*j, "chain.bulge");
    if (const Json* j = p.optional(c, "even_divisions"))
      d.chain.even_divisions = p.boolean(*j, "chain.even_divisions");
    if (const Json* j = p.optional(c, "joints")) {
      const std::string joints = p.string(*j, "chain.joints");
      if (joints != "arc_length" && joints != "curve_parameter")
        p.fail("chain.joints", "arc_length (Blender) or curve_parameter", j);
      d.chain.curve_parameter_joints = joints == "curve_parameter";
    }
  }
}

// "envelope": the bones' envelopes (skin weights), with per-bone overrides.
void parseEnvelope(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* ej = p.optional(root, "envelope")) {
    const Json& e = p.object(*ej, "envelope");
    p.onlyKeys(e, "envelope",
               {"radius_head_mm", "radius_tail_mm", "falloff_mm", "max_influences", "per_bone"});
    if (const Json* j = p.optional(e, "radius_head_mm"))
      d.envelope.radius_head_mm = p.number(*j, "envelope.radius_head_mm");
    if (const Json* j = p.optional(e, "radius_tail_mm"))
      d.envelope.radius_tail_mm = p.number(*j, "envelope.radius_tail_mm");
    if (const Json* j = p.optional(e, "falloff_mm"))
      d.envelope.falloff_mm = p.number(*j, "envelope.falloff_mm");
    if (const Json* j = p.optional(e, "max_influences"))
      d.envelope.max_influences = p.integer(*j, "envelope.max_influences", 1, kMaxInfluences);
    if (const Json* j = p.optional(e, "per_bone")) {
      if (!j->is_array()) p.fail("envelope.per_bone", "an array of bone envelopes", j);
      for (std::size_t i = 0; i < j->size(); ++i) {
        const std::string at = "envelope.per_bone[" + std::to_string(i) + "]";
        const Json& b = p.object((*j)[i], at);
        p.onlyKeys(b, at, {"radius_head_mm", "radius_tail_mm", "falloff_mm", "weight"});
        BoneEnvelope be{d.envelope.radius_head_mm, d.envelope.radius_tail_mm,
                        d.envelope.falloff_mm, 1.0};
        if (const Json* k = p.optional(b, "radius_head_mm")) be.radius_head_mm = p.number(*k, at + ".radius_head_mm");
        if (const Json* k = p.optional(b, "radius_tail_mm")) be.radius_tail_mm = p.number(*k, at + ".radius_tail_mm");
        if (const Json* k = p.optional(b, "falloff_mm")) be.falloff_mm = p.number(*k, at + ".falloff_mm");
        if (const Json* k = p.optional(b, "weight")) be.weight = p.number(*k, at + ".weight");
        d.envelope.per_bone.push_back(be);
      }
    }
  }
}

// "skinning": linear or dual quaternion.
void parseSkinning(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* j = p.optional(root, "skinning")) {
    const std::string s = p.string(*j, "skinning");
    if (s == "linear") d.skinning = SkinningMethod::Linear;
    else if (s == "dual_quaternion") d.skinning = SkinningMethod::DualQuaternion;
    else p.fail("skinning", "linear or dual_quaternion", j);
  }
}

// "jaw": the jaw coil and its hinge (null: no jaw).
void parseJaw(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* jj = p.optional(root, "jaw")) {
    if (jj->is_null()) {
      d.jaw.sensor.clear();
    } else {
      const Json& jaw = p.object(*jj, "jaw");
      p.onlyKeys(jaw, "jaw", {"sensor", "hinge", "pivot_mm", "axis", "min_arc_deg"});
      if (const Json* j = p.optional(jaw, "sensor")) d.jaw.sensor = p.string(*j, "jaw.sensor");
      if (const Json* j = p.optional(jaw, "hinge")) {
        const std::string h = p.string(*j, "jaw.hinge");
        if (h != "fitted" && h != "given") p.fail("jaw.hinge", "fitted or given", j);
        d.jaw.fitted = h == "fitted";
      }
      const Json* pivot = p.optional(jaw, "pivot_mm");
      if (!d.jaw.fitted && !pivot) p.fail("jaw.pivot_mm", "a pivot for a given hinge", nullptr);
      if (pivot) d.jaw.pivot_mm = p.vec3(*pivot, "jaw.pivot_mm");
      if (const Json* j = p.optional(jaw, "axis")) d.jaw.axis = p.vec3(*j, "jaw.axis");
      if (const Json* j = p.optional(jaw, "min_arc_deg")) d.jaw.min_arc_deg = p.number(*j, "jaw.min_arc_deg");
    }
  }
}

// "collision": the soft collision pass against the rigid meshes the file names.
void parseCollision(const Parser& p, const Json& root, const RigFile& out, RigDescription& d) {
  if (const Json* cj = p.optional(root, "collision")) {
    const Json& c = p.object(*cj, "collision");
    p.onlyKeys(c, "collision", {"enabled", "meshes", "margin_mm", "falloff_mm", "rings",
                                "ring_decay", "voxel_mm", "reach_mm", "keep_rest_contact"});
    CollisionDescription& cd = d.collision;
    cd.enabled = true;  // a collision section means collision unless it says otherwise
    if (const Json* j = p.optional(c, "enabled")) cd.enabled = p.boolean(*j, "collision.enabled");
    if (const Json* j = p.optional(c, "meshes")) {
      if (!j->is_array() || j->empty())
        p.fail("collision.meshes", "a non-empty array of \"maxilla\" and/or \"mandible\"", j);
      cd.maxilla = cd.mandible = false;
      for (std::size_t i = 0; i < j->size(); ++i) {
        const std::string at = "collision.meshes[" + std::to_string(i) + "]";
        const std::string m = p.string((*j)[i], at);
        if (m == "maxilla") cd.maxilla = true;
        else if (m == "mandible") cd.mandible = true;
        else p.fail(at, "\"maxilla\" or \"mandible\"", &(*j)[i]);
        if (cd.enabled && (m == "maxilla" ? out.maxilla_mesh : out.mandible_mesh).empty())
          p.fail(at, "a mesh named in meshes." + m, &(*j)[i]);
      }
    } else if (cd.enabled) {  // default: every rigid mesh the file has
      cd.maxilla = !out.maxilla_mesh.empty();
      cd.mandible = !out.mandible_mesh.empty();
      if (!cd.maxilla && !cd.mandible)
        p.fail("collision", "meshes.maxilla or meshes.mandible to collide with", nullptr);
    }
    auto num = [&](const char* key, double& field) {
      if (const Json* j = p.optional(c, key)) field = p.number(*j, std::string("collision.") + key);
    };
    num("margin_mm", cd.margin_mm);
    num("falloff_mm", cd.falloff_mm);
    num("ring_decay", cd.ring_decay);
    num("voxel_mm", cd.voxel_mm);
    num("reach_mm", cd.reach_mm);
    if (const Json* j = p.optional(c, "rings")) cd.rings = p.integer(*j, "collision.rings", 0, 16);
    if (const Json* j = p.optional(c, "keep_rest_contact"))
      cd.keep_rest_contact = p.boolean(*j, "collision.keep_rest_contact");
  }
}

// "pins": coils pinned to the tongue surface.
void parsePins(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* pj = p.optional(root, "pins"); pj && !pj->is_null()) {
    const Json& pins = p.object(*pj, "pins");
    p.onlyKeys(pins, "pins", {"enabled", "radius_mm", "snap_mm", "sensors"});
    PinDescription& pd = d.pins;
    pd.enabled = true;  // a pins section means pins unless it says otherwise
    if (const Json* j = p.optional(pins, "enabled")) pd.enabled = p.boolean(*j, "pins.enabled");
    if (const Json* j = p.optional(pins, "radius_mm")) pd.radius_mm = p.number(*j, "pins.radius_mm");
    if (const Json* j = p.optional(pins, "snap_mm")) pd.snap_mm = p.number(*j, "pins.snap_mm");
    if (const Json* j = p.optional(pins, "sensors")) {
      if (!j->is_array()) p.fail("pins.sensors", "an array of hook sensor names", j);
      for (std::size_t i = 0; i < j->size(); ++i)
        pd.sensors.push_back(p.string((*j)[i], "pins.sensors[" + std::to_string(i) + "]"));
    }
  }
}

// "lateral" and "bind_pose".
void parseLateralAndBindPose(const Parser& p, const Json& root, RigDescription& d) {
  if (const Json* j = p.optional(root, "lateral")) d.lateral = p.vec3(*j, "lateral");
  if (const Json* bj = p.optional(root, "bind_pose")) {
    const Json& b = p.object(*bj, "bind_pose");
    for (auto it = b.begin(); it != b.end(); ++it)
      d.bind_pose_mm.push_back({it.key(), p.vec3(it.value(), "bind_pose." + it.key())});
  }
}

// Every sensor the rig reads needs a bind position when a bind pose is given.
void checkBindPose(const Parser& p, const RigDescription& d) {
  if (!d.bind_pose_mm.empty()) {
    auto has = [&](const std::string& s) {
      for (const auto& [k, v] : d.bind_pose_mm)
        if (k == s) return true;
      return false;
    };
    for (const auto& h : d.hooks)
      if (!has(h.sensor)) p.fail("bind_pose." + h.sensor, "the bind position of a hooked coil", nullptr);
    if (!d.jaw.sensor.empty() && !has(d.jaw.sensor))
      p.fail("bind_pose." + d.jaw.sensor, "the bind position of the jaw coil", nullptr);
  }
}

}  // namespace

RigFile parseRigFile(std::string_view text, const std::string& file) {
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    throw FormatError::atOffset(file, e.byte > 0 ? e.byte - 1 : 0, "valid JSON", e.what());
  } catch (const Json::exception& e) {  // out_of_range: a number too large for a double
    throw FormatError::inFile(file, "valid JSON", e.what());
  }
  const Parser p(file);
  p.object(root, "(top level)");
  p.onlyKeys(root, "", {"format", "version", "units", "comment", "meshes", "curve", "hooks",
                        "chain", "envelope", "skinning", "jaw", "collision", "pins", "lateral",
                        "bind_pose"});
  if (p.string(p.required(root, "", "format"), "format") != "emalive-rig")
    p.fail("format", "\"emalive-rig\"", &root["format"]);
  if (p.integer(p.required(root, "", "version"), "version", 1, 1000) != 1)
    p.fail("version", "1", &root["version"]);
  if (const Json* u = p.optional(root, "units"); u && p.string(*u, "units") != "mm")
    p.fail("units", "\"mm\"", u);

  RigFile out;
  RigDescription& d = out.rig;

  parseMeshes(p, root, out);
  parseCurve(p, root, d);
  parseHooks(p, root, d);
  parseChain(p, root, d);
  parseEnvelope(p, root, d);
  parseSkinning(p, root, d);
  parseJaw(p, root, d);
  parseCollision(p, root, out, d);
  parsePins(p, root, d);
  parseLateralAndBindPose(p, root, d);
  if (std::string m = d.validate(); !m.empty()) throw FormatError::inFile(file, m, "");
  checkBindPose(p, d);
  return out;
}

namespace {
// Pretty JSON with arrays of numbers (points, index lists) kept on one line.
bool isFlat(const OJson& j) {
  if (!j.is_array()) return !j.is_object();
  for (const auto& e : j)
    if (e.is_object() || (e.is_array() && !isFlat(e))) return false;
  return true;
}
std::string flat(const OJson& j) {
  if (!j.is_array()) return j.dump();
  std::string r = "[";
  for (std::size_t i = 0; i < j.size(); ++i) r += (i ? ", " : "") + flat(j[i]);
  return r + "]";
}
void pretty(const OJson& j, int indent, std::string& out) {
  const std::string pad(indent + 2, ' ');
  if (isFlat(j)) {
    out += flat(j);
    return;
  }
  const bool obj = j.is_object();
  out += obj ? "{\n" : "[\n";
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    out += pad;
    if (obj) out += OJson(it.key()).dump() + ": ";
    pretty(*it, indent + 2, out);
    out += i + 1 < j.size() ? ",\n" : "\n";
  }
  out += std::string(indent, ' ') + (obj ? "}" : "]");
}
}  // namespace

std::string writeRigFile(const RigFile& f) {
  const RigDescription& d = f.rig;
  auto v3 = [](const Eigen::Vector3d& v) { return OJson::array({v.x(), v.y(), v.z()}); };
  OJson j;
  j["format"] = "emalive-rig";
  j["version"] = 1;
  j["units"] = "mm";
  j["comment"] = "Head frame: origin at the upper incisor tip, x anterior, y left, z up.";
  OJson meshes;
  meshes["tongue"] = f.tongue_mesh;
  if (!f.maxilla_mesh.empty()) meshes["maxilla"] = f.maxilla_mesh;
  if (!f.mandible_mesh.empty()) meshes["mandible"] = f.mandible_mesh;
  j["meshes"] = meshes;
  OJson curve;
  curve["order"] = d.curve.order;
  curve["resolution"] = d.curve.resolution;
  OJson pts = OJson::array();
  for (std::size_t i = 0; i < d.curve.points_mm.size(); ++i) {
    OJson q = v3(d.curve.points_mm[i]);
    if (!d.curve.weights.empty()) q.push_back(d.curve.weights[i]);
    pts.push_back(q);
  }
  curve["points"] = pts;
  curve["jaw_carried"] = d.curve.jaw_carried;
  j["curve"] = curve;
  OJson hooks = OJson::array();
  for (const auto& h : d.hooks) {
    OJson o;
    o["sensor"] = h.sensor;
    o["points"] = h.points;
    o["strength"] = h.strength;
    o["falloff"] = std::string(falloffShapeName(h.falloff));
    if (h.falloff != FalloffShape::None) o["radius_mm"] = h.radius_mm;
    hooks.push_back(o);
  }
  j["hooks"] = hooks;
  OJson chain;
  chain["bones"] = d.chain.bone_count;
  chain["stretch"] = std::string(stretchModeName(d.chain.stretch));
  chain["xz_scale"] = std::string(xzScaleModeName(d.chain.xz_scale));
  chain["bulge"] = d.chain.bulge;
  chain["even_divisions"] = d.chain.even_divisions;
  if (d.chain.curve_parameter_joints) chain["joints"] = "curve_parameter";
  j["chain"] = chain;
  OJson env;
  env["radius_head_mm"] = d.envelope.radius_head_mm;
  env["radius_tail_mm"] = d.envelope.radius_tail_mm;
  env["falloff_mm"] = d.envelope.falloff_mm;
  env["max_influences"] = d.envelope.max_influences;
  if (!d.envelope.per_bone.empty()) {
    OJson pb = OJson::array();
    for (const auto& b : d.envelope.per_bone)
      pb.push_back({{"radius_head_mm", b.radius_head_mm}, {"radius_tail_mm", b.radius_tail_mm},
                    {"falloff_mm", b.falloff_mm}, {"weight", b.weight}});
    env["per_bone"] = pb;
  }
  j["envelope"] = env;
  j["skinning"] = d.skinning == SkinningMethod::Linear ? "linear" : "dual_quaternion";
  if (d.jaw.sensor.empty()) {
    j["jaw"] = nullptr;
  } else {
    OJson jaw;
    jaw["sensor"] = d.jaw.sensor;
    jaw["hinge"] = d.jaw.fitted ? "fitted" : "given";
    jaw["pivot_mm"] = v3(d.jaw.pivot_mm);
    jaw["axis"] = v3(d.jaw.axis);
    jaw["min_arc_deg"] = d.jaw.min_arc_deg;
    j["jaw"] = jaw;
  }
  if (d.collision.enabled) {
    const CollisionDescription& c = d.collision;
    OJson col;
    col["enabled"] = true;
    OJson names = OJson::array();
    if (c.maxilla) names.push_back("maxilla");
    if (c.mandible) names.push_back("mandible");
    col["meshes"] = names;
    col["margin_mm"] = c.margin_mm;
    col["falloff_mm"] = c.falloff_mm;
    col["rings"] = c.rings;
    col["ring_decay"] = c.ring_decay;
    col["voxel_mm"] = c.voxel_mm;
    col["reach_mm"] = c.reach_mm;
    col["keep_rest_contact"] = c.keep_rest_contact;
    j["collision"] = col;
  }
  if (d.pins.enabled) {
    OJson pins;
    pins["enabled"] = true;
    pins["radius_mm"] = d.pins.radius_mm;
    pins["snap_mm"] = d.pins.snap_mm;
    if (!d.pins.sensors.empty()) pins["sensors"] = d.pins.sensors;
    j["pins"] = pins;
  }
  j["lateral"] = v3(d.lateral);
  OJson bind = OJson::object();
  for (const auto& [k, v] : d.bind_pose_mm) bind[k] = v3(v);
  j["bind_pose"] = bind;
  std::string out;
  pretty(j, 0, out);
  return out + "\n";
}

TriMesh toTriMesh(const protocol::Mesh& mesh) {
  TriMesh t;
  const auto n = static_cast<Eigen::Index>(mesh.positions.size());
  t.positions_mm.resize(3, n);
  for (Eigen::Index v = 0; v < n; ++v)
    t.positions_mm.col(v) << mesh.positions[v][0], mesh.positions[v][1], mesh.positions[v][2];
  if (mesh.normals.size() == mesh.positions.size() && n > 0) {
    t.normals.resize(3, n);
    for (Eigen::Index v = 0; v < n; ++v) {
      Eigen::Vector3f nv(mesh.normals[v][0], mesh.normals[v][1], mesh.normals[v][2]);
      const float len = nv.norm();
      t.normals.col(v) = len > 0.0f ? Eigen::Vector3f(nv / len) : Eigen::Vector3f::UnitZ();
    }
  }
  t.triangles.resize(3, static_cast<Eigen::Index>(mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) t.triangles(k, i) = static_cast<int>(mesh.triangles[i][k]);
  return t;
}

protocol::Mesh toMesh(const Eigen::Matrix3Xf& positions, const Eigen::Matrix3Xf& normals,
                      const Eigen::Matrix3Xi& triangles) {
  protocol::Mesh m;
  m.positions.resize(positions.cols());
  for (Eigen::Index v = 0; v < positions.cols(); ++v)
    m.positions[v] = {positions(0, v), positions(1, v), positions(2, v)};
  if (normals.cols() == positions.cols()) {
    m.normals.resize(normals.cols());
    for (Eigen::Index v = 0; v < normals.cols(); ++v)
      m.normals[v] = {normals(0, v), normals(1, v), normals(2, v)};
  }
  m.triangles.resize(triangles.cols());
  for (Eigen::Index t = 0; t < triangles.cols(); ++t)
    m.triangles[t] = {static_cast<std::uint32_t>(triangles(0, t)),
                      static_cast<std::uint32_t>(triangles(1, t)),
                      static_cast<std::uint32_t>(triangles(2, t))};
  return m;
}

protocol::Mesh toMesh(const TriMesh& mesh) {
  return toMesh(mesh.positions_mm, mesh.normals, mesh.triangles);
}

LoadedRig loadRigFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError::inFile(name, "a readable rig file", "cannot open it");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LoadedRig r;
  r.file = parseRigFile(text, name);
  const std::filesystem::path dir = path.parent_path();
  auto load = [&](const std::string& rel, const char* what) {
    TriMesh t = toTriMesh(protocol::readMeshFile(dir / rel));
    if (std::string m = checkMesh(t, what); !m.empty())
      throw FormatError::inFile((dir / rel).string(), "a valid mesh", m);
    return t;
  };
  r.tongue = load(r.file.tongue_mesh, "tongue");
  if (!r.file.maxilla_mesh.empty()) r.maxilla = load(r.file.maxilla_mesh, "maxilla");
  if (!r.file.mandible_mesh.empty()) r.mandible = load(r.file.mandible_mesh, "mandible");
  return r;
}

Rig makeRig(const LoadedRig& loaded, const std::string& file_name) {
  try {
    return Rig(loaded.file.rig, loaded.tongue, loaded.maxilla, loaded.mandible);
  } catch (const RigError& e) {
    throw FormatError::inFile(file_name, "a rig whose envelopes and hooks fit its meshes", e.what());
  }
}

}  // namespace emalive::core::rig::io
