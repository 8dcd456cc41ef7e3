#pragma once
// Envelope weights as Blender's distfactor_to_bone + ARMATURE_ENVELOPE parenting: a vertex's
// distance to a rest bone is taken to the head sphere before the head, to the tail sphere past
// the tail, else perpendicular to the segment with the radius lerped along the bone; weight 1
// inside the radius, 1 − (d − r)²/dist² in the falloff shell, 0 beyond, × the bone's weight.
// Baked once: the top kMaxInfluences bones per vertex, each less the strongest dropped factor (so
// weights stay continuous where the kept set changes), renormalised to sum 1.
#include "server/core/rig/spline_ik.hpp"

#include <Eigen/Core>

#include <vector>

namespace emalive::core::rig {

constexpr int kMaxInfluences = 4;

struct BoneEnvelope {
  double radius_head_mm = 5.0;
  double radius_tail_mm = 5.0;
  double falloff_mm = 10.0;  // Blender's envelope "distance"
  double weight = 1.0;
};

double envelopeFactor(const Eigen::Vector3d& v, const Eigen::Vector3d& head,
                      const Eigen::Vector3d& tail, double radius_head, double radius_tail,
                      double falloff);

// Per vertex up to kMaxInfluences (bone, weight) pairs; unused slots have weight 0 and repeat
// the first bone. Columns are vertices.
struct SkinWeights {
  Eigen::Matrix<int, kMaxInfluences, Eigen::Dynamic> bones;
  Eigen::Matrix<float, kMaxInfluences, Eigen::Dynamic> weights;
  int vertexCount() const { return static_cast<int>(bones.cols()); }
};

// Bakes the weights of `positions` (3 × n, mm) against the rest bones. max_influences in
// 1..kMaxInfluences. Throws RigError naming the first vertex no envelope reaches (index and
// position, and how far the nearest envelope shell is).
SkinWeights bakeEnvelopeWeights(const Eigen::Matrix3Xf& positions,
                                const std::vector<BonePose>& rest_bones,
                                const std::vector<BoneEnvelope>& envelopes,
                                int max_influences = kMaxInfluences);

}  // namespace emalive::core::rig
