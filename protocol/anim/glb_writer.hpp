#pragma once
// A small, explicit glTF 2.0 binary (.glb) writer for one animated speech session
// (docs/animate.md): a deforming mesh (the tongue) as a base mesh plus a few morph targets
// whose weights are keyframed at every frame's time stamp (LINEAR), and rigid meshes (maxilla,
// mandible) as nodes, optionally animated by a translation + rotation channel. The targets are
// whatever the caller chose (emalive animate: the mean offset with weight 1 and a PCA basis,
// core/anim/morph_basis.hpp); the writer only lays them out.
//
// Units and axes: the caller passes glTF coordinates already (metres, +Y up, +Z the asset's
// front); see toGltf() in cli/animate_output.cpp for the head-frame mapping.
//
// Size: 24 bytes per vertex per target (position and normal delta, float32) plus
// frames × targets weights: linear in the number of frames. The file is validated by the
// Khronos glTF validator in the tests (tests/cli/animate_gltf_validate.*): every accessor has a
// bufferView of its own, morph POSITION accessors carry min/max.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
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

// One morph target: position and normal deltas from the base, one per base vertex.
struct GlbMorphTarget {
  std::string name;  // in mesh.extras.targetNames
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 3>> normals;
};

struct GlbAnimation {
  std::string scene_name = "emalive session";
  std::string generator = "emalive";
  std::vector<double> times_s;  // frame time stamps, strictly increasing, first >= 0
  GlbMesh morph_base;           // the deforming mesh at rest (its base positions and normals)
  std::vector<GlbMorphTarget> morph_targets;
  std::vector<float> morph_weights;  // frames × targets, frame-major (frame f's weights together)
  std::vector<std::pair<std::string, double>> morph_extras;  // numbers for the mesh's extras (e.g. the basis error)
  std::vector<GlbRigidNode> rigid;
};

// Writes the .glb. Throws FormatError when the file cannot be written or would exceed the GLB's
// 4 GiB, std::invalid_argument when the animation is inconsistent (sizes, non-increasing times,
// no frames, no morph targets).
// Returns the number of bytes written.
std::uint64_t writeAnimatedGlb(const std::string& path, const GlbAnimation& animation);

}  // namespace emalive::protocol
