#pragma once
// Output side of `emalive animate` (docs/animate.md, docs/formats.md):
// - writeAnimationGlb: one glTF 2.0 binary, metres, glTF axes (+Y up, +Z the speaker's front,
//   +X the speaker's left: glTF (x, y, z) = head (y, z, x), a rotation, so triangles keep their
//   winding). Nodes "tongue" (the bind-pose mesh with a reduced morph basis: the mean offset,
//   weight 1 throughout, and K PCA components whose weights are keyed at every frame,
//   core/anim/morph_basis.hpp), "maxilla" (static), "mandible" (translation + rotation
//   channels from T_head_mandible).
// - writeAnimationSequence: DIR/tongue_NNNNNN.ply|.obj per frame (mm, head frame, like the rig's
//   own meshes), DIR/maxilla.* and DIR/mandible.* at rest once, and DIR/frames.csv with the time
//   stamps, the jaw angle and T_head_mandible (row-major 3 × 4, mm) of every frame.
#include <cstdint>
#include <string>

#include "protocol/anim/mesh_sequence_writer.hpp"
#include "server/cli/animate_rig.hpp"
#include "server/core/anim/morph_basis.hpp"

namespace emalive::cli {

class ProgressBar;

// What the .glb holds, for the summary.
struct GlbOutputSummary {
  std::uint64_t bytes = 0;
  int components = 0;        // K, besides the mean target
  double max_error_mm = 0;   // worst tongue vertex error over all frames vs the exact rig output
  bool meets_bound = false;  // max_error_mm <= options.max_error
  int passes = 0;            // rig evaluations per frame for the basis
};

// Throw FormatError when a file cannot be written. The bar counts rig evaluations (3 per frame
// unless the basis needs power iterations: 3 more each).
GlbOutputSummary writeAnimationGlb(AnimateRig& rig, const std::string& path, const core::anim::MorphBasisOptions& basis,
                                   ProgressBar* bar = nullptr);
// Returns the bytes written.
std::uint64_t writeAnimationSequence(AnimateRig& rig, const std::string& dir, protocol::SequenceFormat format,
                                     ProgressBar* bar = nullptr);

}  // namespace emalive::cli
