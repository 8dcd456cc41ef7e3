#include "protocol/anim/glb_writer.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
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

void appendBytes(std::string& bin, const void* data, std::size_t bytes) {
  bin.append(static_cast<const char*>(data), bytes);
}

struct Bounds {
  std::array<float, 3> min{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::max()};
  std::array<float, 3> max{std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                           std::numeric_limits<float>::lowest()};
  void add(const std::array<float, 3>& p) {
    for (int k = 0; k < 3; ++k) {
      min[k] = std::min(min[k], p[k]);
      max[k] = std::max(max[k], p[k]);
    }
  }
};

// Collects bufferViews and accessors; `bin` is the in-memory head of the BIN chunk.
class Layout {
 public:
  json views = json::array(), accessors = json::array();
  std::string bin;

  int view(std::uint64_t offset, std::uint64_t length, int target) {
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target != 0) v["target"] = target;
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
  // An accessor over bytes appended to `bin` now.
  int inlineAccessor(const void* data, std::size_t count, const char* type, int components, int component_type,
                     int target, json extra = json::object()) {
    const std::uint64_t offset = bin.size();
    appendBytes(bin, data, count * components * 4);
    return accessor(view(offset, count * components * 4, target), 0, count, type, component_type, std::move(extra));
  }
  int accessor(int view_index, std::uint64_t offset, std::size_t count, const char* type, int component_type,
               json extra = json::object()) {
    json a = {{"bufferView", view_index}, {"byteOffset", offset}, {"componentType", component_type},
              {"count", count}, {"type", type}};
    a.update(extra);
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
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
  Bounds b;
  for (const auto& p : m.positions) b.add(p);
  const int pos = layout.inlineAccessor(m.positions.data(), m.positions.size(), "VEC3", 3, kFloat, kArrayBuffer,
                                        {{"min", b.min}, {"max", b.max}});
  const int nrm = layout.inlineAccessor(m.normals.data(), m.normals.size(), "VEC3", 3, kFloat, kArrayBuffer);
  const int idx = layout.inlineAccessor(m.triangles.data(), m.triangles.size() * 3, "SCALAR", 1, kUnsignedInt,
                                        kElementArrayBuffer);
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

}  // namespace

std::uint64_t writeAnimatedGlb(const std::string& path, const GlbAnimation& anim, const GlbFrameSource& frames) {
  const std::size_t n = anim.times_s.size();
  if (n == 0) throw std::invalid_argument("glb: no frames");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(anim.times_s[i]) || anim.times_s[i] < 0 || (i > 0 && !(anim.times_s[i] > anim.times_s[i - 1])))
      throw std::invalid_argument("glb: frame time stamps must be finite, >= 0 and strictly increasing");
  checkMesh(anim.morph_base);
  for (const GlbRigidNode& r : anim.rigid) {
    checkMesh(r.mesh);
    if (!r.poses.empty() && r.poses.size() != n)
      throw std::invalid_argument("glb: node '" + r.mesh.name + "' needs one pose per frame");
  }
  const std::size_t v = anim.morph_base.positions.size();

  // Pass 1: bounds of every morph target's position delta (glTF requires min/max on them).
  std::vector<Bounds> target_bounds(n);
  Vec3s pos(v), nrm(v);
  for (std::size_t f = 0; f < n; ++f) {
    frames(f, pos, nrm);
    if (pos.size() != v || nrm.size() != v) throw std::invalid_argument("glb: a frame has the wrong vertex count");
    for (std::size_t i = 0; i < v; ++i) {
      const auto& b = anim.morph_base.positions[i];
      target_bounds[f].add({pos[i][0] - b[0], pos[i][1] - b[1], pos[i][2] - b[2]});
    }
  }

  Layout layout;
  json nodes = json::array(), meshes = json::array(), samplers = json::array(), channels = json::array();

  // The deforming mesh: base + one target per frame; weights default to 0 (the base).
  json morph = addPrimitive(layout, anim.morph_base);
  std::vector<float> times(anim.times_s.begin(), anim.times_s.end());
  const int time_acc = layout.inlineAccessor(times.data(), n, "SCALAR", 1, kFloat, 0,
                                             {{"min", {times.front()}}, {"max", {times.back()}}});
  for (std::size_t k = 0; k < anim.rigid.size(); ++k) {
    const GlbRigidNode& r = anim.rigid[k];
    const int mesh_index = static_cast<int>(k) + 1;  // the morph mesh and node come first
    const int node_index = static_cast<int>(k) + 1;
    meshes.push_back({{"name", r.mesh.name}, {"primitives", json::array({addPrimitive(layout, r.mesh)})}});
    json node = {{"name", r.mesh.name}, {"mesh", mesh_index}};
    if (!r.poses.empty()) {
      std::vector<std::array<float, 3>> t;
      for (const GlbPose& p : r.poses) t.push_back(p.translation);
      const auto q = continuousRotations(r.poses);
      node["translation"] = t.front();
      node["rotation"] = q.front();
      const int t_acc = layout.inlineAccessor(t.data(), n, "VEC3", 3, kFloat, 0);
      const int q_acc = layout.inlineAccessor(q.data(), n, "VEC4", 4, kFloat, 0);
      samplers.push_back({{"input", time_acc}, {"output", t_acc}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node_index}, {"path", "translation"}}}});
      samplers.push_back({{"input", time_acc}, {"output", q_acc}, {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node_index}, {"path", "rotation"}}}});
    }
    nodes.push_back(node);
  }

  // Streamed views: weights (n × n), then per frame [position deltas | normal deltas].
  const std::uint64_t weights_offset = layout.bin.size();
  const std::uint64_t weights_bytes = static_cast<std::uint64_t>(n) * n * 4;
  const int weights_view = layout.view(weights_offset, weights_bytes, 0);
  const int weights_acc = layout.accessor(weights_view, 0, n * n, "SCALAR", kFloat);
  const std::uint64_t frame_bytes = static_cast<std::uint64_t>(v) * 24;
  const std::uint64_t targets_offset = weights_offset + weights_bytes;
  const int targets_view = layout.view(targets_offset, frame_bytes * n, kArrayBuffer);
  json targets = json::array(), target_names = json::array();
  for (std::size_t f = 0; f < n; ++f) {
    const int p = layout.accessor(targets_view, f * frame_bytes, v, "VEC3", kFloat,
                                  {{"min", target_bounds[f].min}, {"max", target_bounds[f].max}});
    const int q = layout.accessor(targets_view, f * frame_bytes + v * 12, v, "VEC3", kFloat);
    targets.push_back({{"POSITION", p}, {"NORMAL", q}});
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu", f);
    target_names.push_back(name);
  }
  morph["targets"] = targets;
  meshes.insert(meshes.begin(), json{{"name", anim.morph_base.name},
                                     {"primitives", json::array({morph})},
                                     {"extras", {{"targetNames", target_names}}}});
  nodes.insert(nodes.begin(), json{{"name", anim.morph_base.name}, {"mesh", 0}});
  samplers.push_back({{"input", time_acc}, {"output", weights_acc}, {"interpolation", "LINEAR"}});
  channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", 0}, {"path", "weights"}}}});

  const std::uint64_t bin_bytes = targets_offset + frame_bytes * n;
  json scene_nodes = json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", anim.generator}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({json{{"name", anim.scene_name}, {"nodes", scene_nodes}}});
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["animations"] = json::array({json{{"name", anim.scene_name}, {"samplers", samplers}, {"channels", channels}}});
  doc["buffers"] = json::array({json{{"byteLength", bin_bytes}}});
  doc["bufferViews"] = layout.views;
  doc["accessors"] = layout.accessors;
  std::string text = doc.dump();
  text.append((4 - text.size() % 4) % 4, ' ');
  const std::uint64_t bin_padded = (bin_bytes + 3) / 4 * 4;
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
  std::vector<float> row(n, 0.0f);
  for (std::size_t f = 0; f < n; ++f) {
    row[f] = 1.0f;
    out.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(n * 4));
    row[f] = 0.0f;
  }
  // Pass 2: the deltas themselves.
  std::vector<float> deltas(v * 6);
  for (std::size_t f = 0; f < n; ++f) {
    frames(f, pos, nrm);
    for (std::size_t i = 0; i < v; ++i)
      for (int k = 0; k < 3; ++k) {
        deltas[i * 3 + k] = pos[i][k] - anim.morph_base.positions[i][k];
        deltas[(v + i) * 3 + k] = nrm[i][k] - anim.morph_base.normals[i][k];
      }
    out.write(reinterpret_cast<const char*>(deltas.data()), static_cast<std::streamsize>(deltas.size() * 4));
  }
  const char zeros[4] = {0, 0, 0, 0};
  out.write(zeros, static_cast<std::streamsize>(bin_padded - bin_bytes));
  out.close();
  if (!out) throw FormatError::inFile(path, "a writable file", "write failed");
  return total;
}

}  // namespace emalive::protocol
