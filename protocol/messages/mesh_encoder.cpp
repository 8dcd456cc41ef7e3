#include "protocol/messages/mesh_encoder.hpp"

#include <algorithm>
#include <cmath>

#include "protocol/messages/binary_header.hpp"

namespace emalive::protocol {
namespace {

constexpr double kQuantSteps = 65534.0;  // q in [-32767, 32767]

void appendPrefix(std::string& out, std::uint32_t v, const std::array<float, 12>& jaw,
                  const std::array<float, 6>& bounds) {
  appendLe<std::uint32_t>(out, v);
  appendLe<std::uint32_t>(out, 0);
  for (float x : jaw) appendLe<float>(out, x);
  for (float x : bounds) appendLe<float>(out, x);
}

std::string startMessage(const FrameTimes& times, std::uint16_t flags, std::size_t vertices,
                         std::size_t bytes_per_value) {
  BinaryHeader h;
  h.kind = BinaryKind::Mesh;
  h.flags = flags;
  h.payload_bytes = static_cast<std::uint32_t>(kMeshPrefixBytes + vertices * 3 * bytes_per_value);
  h.times = times;
  std::string out;
  out.reserve(kBinaryHeaderBytes + h.payload_bytes);
  appendBinaryHeader(out, h);
  return out;
}

}  // namespace

MeshEncoder::MeshEncoder(MeshEncoding encoding, int keyframe_interval)
    : encoding_(encoding), keyframe_interval_(std::max(1, keyframe_interval)) {}

std::string MeshEncoder::encodeFloat(const FrameTimes& times, const MeshFrame& mesh) {
  const std::size_t v = mesh.tongue_xyz.size() / 3;
  std::string out = startMessage(times, kMeshFlagKeyframe, v, 4);
  appendPrefix(out, static_cast<std::uint32_t>(v), mesh.jaw_T, {});
  const std::size_t at = out.size();
  out.resize(at + v * 3 * 4);
  std::memcpy(out.data() + at, mesh.tongue_xyz.data(), v * 3 * 4);
  return out;
}

// Quantises against bounds_; false if a vertex lies outside them (or is not finite).
bool MeshEncoder::quantise(const MeshFrame& mesh, std::vector<std::int16_t>& q) const {
  // Every value is quantised even after one that is outside (the caller may keep q for a
  // keyframe whose outside values are only the non-finite ones); outside values are clamped.
  q.resize(mesh.tongue_xyz.size());
  bool all_inside = true;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const int axis = static_cast<int>(i % 3);
    const double lo = bounds_[axis], hi = bounds_[3 + axis];
    const double x = mesh.tongue_xyz[i];
    if (!(x >= lo && x <= hi)) {
      all_inside = false;
      q[i] = x > hi ? 32767 : -32767;
      continue;
    }
    const double u = (x - lo) / (hi - lo);
    q[i] = static_cast<std::int16_t>(std::lround(u * kQuantSteps - 32767.0));
  }
  return all_inside;
}

std::string MeshEncoder::encode(const FrameTimes& times, const MeshFrame& mesh,
                                bool force_keyframe) {
  if (encoding_ == MeshEncoding::Float32) return encodeFloat(times, mesh);
  const std::size_t v = mesh.tongue_xyz.size() / 3;
  std::vector<std::int16_t> q;
  bool keyframe = force_keyframe || !have_state_ || since_keyframe_ + 1 >= keyframe_interval_ ||
                  prev_q_.size() != v * 3 || !quantise(mesh, q);
  std::vector<std::int16_t> delta;
  if (!keyframe) {
    delta.resize(q.size());
    for (std::size_t i = 0; i < q.size() && !keyframe; ++i) {
      const int d = int(q[i]) - int(prev_q_[i]);
      if (d < -32768 || d > 32767) keyframe = true;
      delta[i] = static_cast<std::int16_t>(d);
    }
  }
  if (keyframe) {
    // New bounds: this frame's box with a margin, so that the following deltas stay inside.
    std::array<float, 6> b{1e30f, 1e30f, 1e30f, -1e30f, -1e30f, -1e30f};
    for (std::size_t i = 0; i < mesh.tongue_xyz.size(); ++i) {
      const float x = mesh.tongue_xyz[i];
      if (!std::isfinite(x)) continue;
      b[i % 3] = std::min(b[i % 3], x);
      b[3 + i % 3] = std::max(b[3 + i % 3], x);
    }
    for (int a = 0; a < 3; ++a) {
      if (b[a] > b[3 + a]) b[a] = b[3 + a] = 0.0f;  // no finite vertex on this axis
      const float margin = std::max(5.0f, 0.25f * (b[3 + a] - b[a]));
      b[a] -= margin;
      b[3 + a] += margin;
    }
    bounds_ = b;
    if (!quantise(mesh, q)) {
      // Only non-finite values can be outside: send them as the box minimum.
      for (std::size_t i = 0; i < mesh.tongue_xyz.size(); ++i)
        if (!std::isfinite(mesh.tongue_xyz[i])) q[i] = -32767;
    }
    since_keyframe_ = 0;
  } else {
    ++since_keyframe_;
  }
  have_state_ = true;
  const std::uint16_t flags = kMeshFlagInt16 | (keyframe ? kMeshFlagKeyframe : kMeshFlagDelta);
  std::string out = startMessage(times, flags, v, 2);
  appendPrefix(out, static_cast<std::uint32_t>(v), mesh.jaw_T, bounds_);
  const std::vector<std::int16_t>& values = keyframe ? q : delta;
  const std::size_t at = out.size();
  out.resize(at + values.size() * 2);
  std::memcpy(out.data() + at, values.data(), values.size() * 2);
  prev_q_ = std::move(q);
  return out;
}

std::optional<DecodedMesh> MeshDecoder::decode(std::string_view message) {
  auto h = readBinaryHeader(message);
  if (!h || h->kind != BinaryKind::Mesh || h->payload_bytes < kMeshPrefixBytes) return std::nullopt;
  const char* p = message.data() + kBinaryHeaderBytes;
  DecodedMesh m;
  m.times = h->times;
  m.flags = h->flags;
  const auto v = readLe<std::uint32_t>(p);
  for (int i = 0; i < 12; ++i) m.jaw_T[i] = readLe<float>(p + 8 + 4 * i);
  for (int i = 0; i < 6; ++i) m.bounds[i] = readLe<float>(p + 56 + 4 * i);
  const bool int16 = h->flags & kMeshFlagInt16;
  const bool key = h->flags & kMeshFlagKeyframe;
  const bool delta = h->flags & kMeshFlagDelta;
  if (key == delta || (!int16 && delta)) return std::nullopt;
  const std::size_t bytes = int16 ? 2 : 4;
  if (h->payload_bytes != kMeshPrefixBytes + std::size_t(v) * 3 * bytes) return std::nullopt;
  const char* values = p + kMeshPrefixBytes;
  m.tongue_xyz.resize(std::size_t(v) * 3);
  if (!int16) {
    std::memcpy(m.tongue_xyz.data(), values, m.tongue_xyz.size() * 4);
    return m;
  }
  if (delta && (!have_keyframe_ || q_.size() != m.tongue_xyz.size())) return std::nullopt;
  q_.resize(m.tongue_xyz.size());
  for (std::size_t i = 0; i < q_.size(); ++i) {
    const std::int32_t x = readLe<std::int16_t>(values + 2 * i);
    q_[i] = key ? x : q_[i] + x;
    if (q_[i] < -32767 || q_[i] > 32767) return std::nullopt;
    const int a = static_cast<int>(i % 3);
    m.tongue_xyz[i] = static_cast<float>(
        m.bounds[a] + (q_[i] + 32767.0) / kQuantSteps * (m.bounds[3 + a] - m.bounds[a]));
  }
  have_keyframe_ = true;
  return m;
}

std::string encodeTemplateMesh(const FrameTimes& times, const MeshFrame& mesh) {
  std::string m = MeshEncoder(MeshEncoding::Float32).encode(times, mesh, true);
  m[0] = static_cast<char>(BinaryKind::TemplateMesh);
  return m;
}

}  // namespace emalive::protocol
