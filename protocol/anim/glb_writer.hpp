#pragma once
// A small, explicit glTF 2.0 binary (.glb) writer for one animated speech session
// (docs/animate.md): a deforming mesh (the tongue) as morph targets, one target per frame, and
// rigid meshes (maxilla, mandible) as nodes, optionally animated by a translation + rotation
// channel. Every frame is a keyframe at its own time stamp (the samplers' input), so the
// animation covers every frame; the morph weights of frame i are the unit vector e_i with LINEAR
// interpolation, which reproduces frame i exactly at its time and blends neighbours in between.
//
// Units and axes: the caller passes glTF coordinates already (metres, +Y up, +Z the asset's
// front); see toGltfAxes() in cli/animate_* for the head-frame mapping.
//
// Size: each frame stores a position and a normal delta per vertex (24 bytes), and the weights
// accessor holds frames² floats; decimate the frames (emalive animate --rate) for long sessions.
// The BIN chunk is streamed: the frames are requested twice (min/max for the JSON, then the
// bytes), so nothing of size frames × vertices is held in memory.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace emalive::protocol {

struct GlbMesh {
  std::string name;
  std::vector<std::array<float, 3>> positions;  // glTF axes, metres
  std::vector<std::array<float, 3>> normals;    // unit length, one per position
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// A node's transform: translation (metres) and rotation quaternion (x, y, z, w), as glTF stores.
struct GlbPose {
  std::array<float, 3> translation{0, 0, 0};
  std::array<float, 4> rotation{0, 0, 0, 1};
};

struct GlbRigidNode {
  GlbMesh mesh;
  std::vector<GlbPose> poses;  // empty: static at identity; else one per frame
};

struct GlbAnimation {
  std::string scene_name = "emalive session";
  std::string generator = "emalive";
  std::vector<double> times_s;  // frame time stamps, strictly increasing, first >= 0
  GlbMesh morph_base;           // the deforming mesh at rest (its base positions and normals)
  std::vector<GlbRigidNode> rigid;
};

// Fills the positions and normals of `frame` (0-based, in order 0..frames-1; each pass calls it
// once per frame in increasing order). Sizes are those of morph_base.
using GlbFrameSource =
    std::function<void(std::size_t frame, std::vector<std::array<float, 3>>& positions,
                       std::vector<std::array<float, 3>>& normals)>;

// Writes the .glb. Throws FormatError when the file cannot be written, std::invalid_argument
// when the animation is inconsistent (sizes, non-increasing times, no frames).
// Returns the number of bytes written.
std::uint64_t writeAnimatedGlb(const std::string& path, const GlbAnimation& animation, const GlbFrameSource& frames);

}  // namespace emalive::protocol
