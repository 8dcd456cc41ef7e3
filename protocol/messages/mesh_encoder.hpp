#pragma once
// The `mesh` stream (docs/protocol.md, binary kind 2): deformed tongue vertices and the jaw
// transform, as float32 or as int16 quantised against per-keyframe bounds with keyframes and
// frame-to-frame deltas. An encoder holds one client's delta state; the decoder mirrors it.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/messages/frame_messages.hpp"

namespace emalive::protocol {

enum class MeshEncoding { Float32, Int16 };

constexpr std::uint16_t kMeshFlagInt16 = 1u << 0;
constexpr std::uint16_t kMeshFlagKeyframe = 1u << 1;
constexpr std::uint16_t kMeshFlagDelta = 1u << 2;
constexpr std::size_t kMeshPrefixBytes = 80;  // after the 48-byte header, before the vertices

// One frame's mesh state, as the rig produced it.
struct MeshFrame {
  std::vector<float> tongue_xyz;          // V × 3, mm, head frame
  std::array<float, 12> jaw_T{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};  // row-major 3×4 [R | t]
};

// The template tongue's mesh message: the kind-2 float32 payload under kind 3 (always a keyframe,
// encoded once for every client).
std::string encodeTemplateMesh(const FrameTimes& times, const MeshFrame& mesh);

class MeshEncoder {
 public:
  // keyframe_interval: an int16 keyframe at least every that many messages (≥ 1).
  explicit MeshEncoder(MeshEncoding encoding, int keyframe_interval = 30);

  // Encodes the next message for this client. force_keyframe: the client missed a frame, or
  // just subscribed. Float32 messages are always keyframes.
  std::string encode(const FrameTimes& times, const MeshFrame& mesh, bool force_keyframe = false);

  MeshEncoding encoding() const { return encoding_; }

 private:
  std::string encodeFloat(const FrameTimes& times, const MeshFrame& mesh);
  bool quantise(const MeshFrame& mesh, std::vector<std::int16_t>& q) const;

  MeshEncoding encoding_;
  int keyframe_interval_;
  int since_keyframe_ = 0;
  bool have_state_ = false;
  std::array<float, 6> bounds_{};  // min xyz, max xyz of the current keyframe
  std::vector<std::int16_t> prev_q_;
};

struct DecodedMesh {
  FrameTimes times;
  std::uint16_t flags = 0;
  std::array<float, 12> jaw_T{};
  std::array<float, 6> bounds{};
  std::vector<float> tongue_xyz;
};

// Client side: decodes a sequence of kind-2 messages. nullopt for a malformed message or a
// delta with no keyframe before it.
class MeshDecoder {
 public:
  std::optional<DecodedMesh> decode(std::string_view message);

 private:
  std::vector<std::int32_t> q_;
  bool have_keyframe_ = false;
};

}  // namespace emalive::protocol
