#include "protocol/anim/glb_writer.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "protocol/format_error.hpp"

namespace emalive::protocol {

namespace {

// glTF stores little-endian values; the floats and indices are written as the host holds them.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the GLB writer assumes a little-endian host");

using Vec3s = std::vector<std::array<float, 3>>;
using nlohmann::json;

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Bounds {
  std::array<float, 3> min{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::max()};
  std::array<float, 3> max{std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                           std::numeric_limits<float>::lowest()};
  explicit Bounds(const Vec3s& points) {
    for (const auto& p : points)
      for (int k = 0; k < 3; ++k) {
        min[k] = std::min(min[k], p[k]);
        max[k] = std::max(max[k], p[k]);
      }
  }
};

// Collects bufferViews, accessors and the BIN chunk. Every accessor gets a bufferView of its
// own: tightly packed views need no byteStride (glTF 2.0 requires one on vertex-attribute views
// that several accessors share), and each view stays 4-byte aligned because every element is.
class Layout {
 public:
  json views = json::array(), accessors = json::array();
  std::string bin;

  int add(const void* data, std::size_t count, const char* type, int components, int component_type, int target,
          json extra = json::object()) {
    const std::size_t bytes = count * static_cast<std::size_t>(components) * 4;
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target != 0) v["target"] = target;
    views.push_back(v);
    bin.append(static_cast<const char*>(data), bytes);
    json a = {{"bufferView", views.size() - 1}, {"componentType", component_type}, {"count", count}, {"type", type}};
    a.update(extra);
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }
  int vec3(const Vec3s& v, int target, json extra = json::object()) {
    return add(v.data(), v.size(), "VEC3", 3, kFloat, target, std::move(extra));
  }
};

void checkMesh(const GlbMesh& m) {
  if (m.positions.empty()) throw std::invalid_argument("glb: mesh '" + m.name + "' has no vertices");
  if (m.normals.size() != m.positions.size())
    throw std::invalid_argument("glb: mesh '" + m.name + "' needs one normal per vertex");
  for (const auto& t : m.triangles)
    for (std::uint32_t i : t)
      if (i >= m.positions.size()) throw std::invalid_argument("glb: mesh '" + m.name + "' has a bad triangle index");
}

// Adds a mesh's base attributes; returns its primitive (without targets).
json addPrimitive(Layout& layout, const GlbMesh& m) {
  const Bounds b(m.positions);
  const int pos = layout.vec3(m.positions, kArrayBuffer, {{"min", b.min}, {"max", b.max}});
  const int nrm = layout.vec3(m.normals, kArrayBuffer);
  const int idx = layout.add(m.triangles.data(), m.triangles.size() * 3, "SCALAR", 1, kUnsignedInt, kElementArrayBuffer);
  return {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", idx}, {"mode", 4}};
}

// Quaternions of consecutive frames on the same hemisphere, so LINEAR (slerp) takes the short way.
std::vector<std::array<float, 4>> continuousRotations(const std::vector<GlbPose>& poses) {
  std::vector<std::array<float, 4>> q;
  for (const GlbPose& p : poses) {
    std::array<float, 4> r = p.rotation;
    if (!q.empty()) {
      const auto& prev = q.back();
      if (prev[0] * r[0] + prev[1] * r[1] + prev[2] * r[2] + prev[3] * r[3] < 0)
        for (float& c : r) c = -c;
    }
    q.push_back(r);
  }
  return q;
}

void writeU32(std::ofstream& out, std::uint32_t v) {
  unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                        static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  out.write(reinterpret_cast<const char*>(b), 4);
}

void checkAnimation(const GlbAnimation& anim) {
  const std::size_t n = anim.times_s.size();
  if (n == 0) throw std::invalid_argument("glb: no frames");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(anim.times_s[i]) || anim.times_s[i] < 0 || (i > 0 && !(anim.times_s[i] > anim.times_s[i - 1])))
      throw std::invalid_argument("glb: frame time stamps must be finite, >= 0 and strictly increasing");
  checkMesh(anim.morph_base);
  const std::size_t v = anim.morph_base.positions.size();
  if (anim.morph_targets.empty()) throw std::invalid_argument("glb: the deforming mesh needs at least one morph target");
  for (const GlbMorphTarget& t : anim.morph_targets)
    if (t.positions.size() != v || t.normals.size() != v)
      throw std::invalid_argument("glb: morph target '" + t.name + "' needs one position and one normal delta per vertex (" +
                                  std::to_string(v) + ")");
  if (anim.morph_weights.size() != n * anim.morph_targets.size())
    throw std::invalid_argument("glb: expected frames × targets = " + std::to_string(n * anim.morph_targets.size()) +
                                " morph weights, got " + std::to_string(anim.morph_weights.size()));
  for (float w : anim.morph_weights)
    if (!std::isfinite(w)) throw std::invalid_argument("glb: morph weights must be finite");
  for (const GlbRigidNode& r : anim.rigid) {
    checkMesh(r.mesh);
    if (!r.poses.empty() && r.poses.size() != n)
      throw std::invalid_argument("glb: node '" + r.mesh.name + "' needs one pose per frame");
  }
}

}  // namespace

std::uint64_t writeAnimatedGlb(const std::string& path, const GlbAnimation& anim) {
  checkAnimation(anim);
  const std::size_t n = anim.times_s.size();
  Layout layout;
  json nodes = json::array(), meshes = json::array(), samplers = json::array(), channels = json::array();

  // The deforming mesh: base + targets; node weights default to 0 (the base).
  json morph = addPrimitive(layout, anim.morph_base);
  json targets = json::array(), target_names = json::array();
  for (const GlbMorphTarget& t : anim.morph_targets) {
    const Bounds b(t.positions);  // glTF requires min/max on a target's POSITION
    const int p = layout.vec3(t.positions, kArrayBuffer, {{"min", b.min}, {"max", b.max}});
    const int q = layout.vec3(t.normals, kArrayBuffer);
    targets.push_back({{"POSITION", p}, {"NORMAL", q}});
    target_names.push_back(t.name);
  }
  morph["targets"] = targets;
  json extras = {{"targetNames", target_names}};
  for (const auto& [key, value] : anim.morph_extras) extras[key] = value;
  meshes.push_back(json{{"name", anim.morph_base.name}, {"primitives", json::array({morph})}, {"extras", extras}});
  nodes.push_back(json{{"name", anim.morph_base.name}, {"mesh", 0}});

  std::vector<float> times(anim.times_s.begin(), anim.times_s.end());
  const int time_acc = layout.add(times.data(), n, "SCALAR", 1, kFloat, 0, {{"min", {times.front()}}, {"max", {times.back()}}});
  const int weights_acc = layout.add(anim.morph_weights.data(), anim.morph_weights.size(), "SCALAR", 1, kFloat, 0);
  samplers.push_back({{"input", time_acc}, {"output", weights_acc}, {"interpolation", "LINEAR"}});
  channels.push_back({{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}});

  for (const GlbRigidNode& r : anim.rigid) {
    const int index = static_cast<int>(meshes.size());  // node i shows mesh i
    meshes.push_back({{"name", r.mesh.name}, {"primitives", json::array({addPrimitive(layout, r.mesh)})}});
    json node = {{"name", r.mesh.name}, {"mesh", index}};
    if (!r.poses.empty()) {
      std::vector<std::array<float, 3>> t;
      for (const GlbPose& p : r.poses) t.push_back(p.translation);
      const auto q = continuousRotations(r.poses);
      node["translation"] = t.front();
      node["rotation"] = q.front();
      const int t_acc = layout.vec3(t, 0);
      const int q_acc = layout.add(q.data(), n, "VEC4", 4, kFloat, 0);
      samplers.push_back({{"input", time_acc}, {"output", t_acc}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", index}, {"path", "translation"}}}});
      samplers.push_back({{"input", time_acc}, {"output", q_acc}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", index}, {"path", "rotation"}}}});
    }
    nodes.push_back(node);
  }

  json scene_nodes = json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", anim.generator}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({json{{"name", anim.scene_name}, {"nodes", scene_nodes}}});
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["animations"] = json::array({json{{"name", anim.scene_name}, {"samplers", samplers}, {"channels", channels}}});
  doc["buffers"] = json::array({json{{"byteLength", layout.bin.size()}}});
  doc["bufferViews"] = layout.views;
  doc["accessors"] = layout.accessors;
  std::string text = doc.dump();
  text.append((4 - text.size() % 4) % 4, ' ');
  const std::uint64_t bin_padded = (layout.bin.size() + 3) / 4 * 4;
  const std::uint64_t total = 12 + 8 + text.size() + 8 + bin_padded;
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw FormatError::inFile(path, "a glTF binary below 4 GiB (use a lower --rate or a shorter session)",
                              std::to_string(total) + " bytes");

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FormatError::inFile(path, "a writable file", "cannot create it");
  writeU32(out, kGlbMagic);
  writeU32(out, 2);
  writeU32(out, static_cast<std::uint32_t>(total));
  writeU32(out, static_cast<std::uint32_t>(text.size()));
  writeU32(out, kChunkJson);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  writeU32(out, static_cast<std::uint32_t>(bin_padded));
  writeU32(out, kChunkBin);
  out.write(layout.bin.data(), static_cast<std::streamsize>(layout.bin.size()));
  const char zeros[4] = {0, 0, 0, 0};
  out.write(zeros, static_cast<std::streamsize>(bin_padded - layout.bin.size()));
  out.close();
  if (!out) throw FormatError::inFile(path, "a writable file", "write failed");
  return total;
}

}  // namespace emalive::protocol
