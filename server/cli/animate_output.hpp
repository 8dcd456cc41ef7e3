#pragma once
// Output side of `emalive animate` (docs/animate.md, docs/formats.md):
// - writeAnimationGlb: one glTF 2.0 binary, metres, glTF axes (+Y up, +Z the speaker's front,
//   +X the speaker's left: glTF (x, y, z) = head (y, z, x), a rotation, so triangles keep their
//   winding). Nodes "tongue" (morph targets, one per frame), "maxilla" (static), "mandible"
//   (translation + rotation channels from T_head_mandible).
// - writeAnimationSequence: DIR/tongue_NNNNNN.ply|.obj per frame (mm, head frame, like the rig's
//   own meshes), DIR/maxilla.* and DIR/mandible.* at rest once, and DIR/frames.csv with the time
//   stamps, the jaw angle and T_head_mandible (row-major 3 × 4, mm) of every frame.
#include <cstdint>
#include <string>

#include "protocol/anim/mesh_sequence_writer.hpp"
#include "server/cli/animate_rig.hpp"

namespace emalive::cli {

class ProgressBar;

// Both return the bytes written. Throw FormatError when a file cannot be written.
std::uint64_t writeAnimationGlb(AnimateRig& rig, const std::string& path, ProgressBar* bar = nullptr);
std::uint64_t writeAnimationSequence(AnimateRig& rig, const std::string& dir, protocol::SequenceFormat format,
                                     ProgressBar* bar = nullptr);

}  // namespace emalive::cli
