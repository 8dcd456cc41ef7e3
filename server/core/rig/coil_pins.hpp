#pragma once
// CoilPins: the skinned tongue surface passes through the tongue coils, not only near them.
//
// A coil is glued to the tongue, so the surface point under it moves exactly as the coil does.
// Hooks + spline IK + envelopes reproduce the coil's displacement only approximately (the
// curve is an approximating NURBS, the joints sit at arc-length fractions, the envelopes blend
// several bones): on the real AG501 sweeps the point under a coil drifts by ~1 mm from it
// (docs/rig-evaluation.md). The paper leaves that offset as it is; a biofeedback display that
// draws the coils on the tongue should not. After skinning, each pinned coil's residual (where
// its anchor should be minus where skinning put it) is spread over the surrounding vertices by
// scattered-data interpolation with a compactly supported kernel (Wendland's C² function of
// radius R, positive definite in 3-D, so the P × P system of the anchors is solvable): the
// anchors land exactly on their targets, the correction fades smoothly to zero at R from every
// anchor, and vertices farther away stay bit-for-bit as skinned.
//
// Anchor (set at bind): the rest-surface point nearest the coil's bind position, carried by its
// triangle. Target per frame: the coil minus the part of the bind-time coil-surface gap that is
// kept. With snap_mm = 0 the whole gap is kept: the bind pose gives the rest mesh exactly and
// the pins correct displacements only. With snap_mm > 0 a gap up to snap_mm is closed at bind
// (the surface is brought onto the coil: a local per-speaker fit of the mesh); of a larger gap
// (a coil off the mesh: a poor registration) only snap_mm is closed, so the mesh is never pulled
// far out of shape.
// Normals: first-order, n' = normalise(n − Σ_j ∇φ_j (α_j · n)), the kernel gradient mapped into
// the deformed frame by the anchor triangle's deformation gradient (J⁻ᵀ).
// Set-up (constructor) allocates; apply() is allocation-free.
#include "server/core/rig/surface_point.hpp"
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>

#include <vector>

namespace emalive::core::rig {

struct PinSettings {
  double radius_mm = 20.0;  // support radius of each pin's correction
  double snap_mm = 0.0;     // bind-time coil-surface gap closed (at most); 0 = keep the gap
};

struct Pin {
  int slot = -1;                    // the coil's slot in the rig's coil matrix
  SurfacePoint anchor;              // on the rest tongue
  Eigen::Vector3d kept_gap_mm = Eigen::Vector3d::Zero();  // target = coil − kept_gap
  double bind_gap_mm = 0.0;         // coil to anchor at bind, before snapping
};

struct PinStats {
  float max_correction_mm = 0.0f;   // largest anchor residual corrected this frame
};

class CoilPins {
 public:
  CoilPins() = default;
  // `slots`: the pinned coils' columns in `bind_mm`. Throws RigError on a bad setting or a
  // tongue without triangles.
  CoilPins(const TriMesh& rest, const std::vector<int>& slots, const Eigen::Matrix3Xd& bind_mm,
           const PinSettings& settings);

  bool empty() const { return pins_.empty(); }
  const std::vector<Pin>& pins() const { return pins_; }
  int touchedVertexCount() const { return static_cast<int>(vertex_begin_.size()) - 1; }

  // Moves `positions` (the skinned frame) so that every anchor lands on its target for these
  // coils (3 × slots, the rig's coil matrix; the caller passes finite columns) and corrects
  // `normals` to first order. Allocation-free.
  PinStats apply(const Eigen::Matrix3Xd& coils_mm, Eigen::Matrix3Xf& positions,
                 Eigen::Matrix3Xf& normals);

 private:
  struct Influence {  // one pin on one vertex
    int pin;
    float phi;             // kernel value at the vertex's rest position
    Eigen::Vector3f grad;  // kernel gradient there (rest frame, 1/mm)
  };
  std::vector<Pin> pins_;
  std::vector<Eigen::Matrix3d> rest_frame_inv_;  // per pin: inverse of its anchor triangle's frame
  Eigen::MatrixXd kernel_inverse_;               // (P × P) inverse of the anchors' kernel matrix
  std::vector<int> vertices_;                    // touched vertices, ascending
  std::vector<int> vertex_begin_;                // CSR into influences_, size vertices_ + 1
  std::vector<Influence> influences_;
  Eigen::Matrix3Xd residual_, alpha_;            // per pin (scratch)
  std::vector<Eigen::Matrix3f> grad_map_;        // per pin: J⁻ᵀ this frame (scratch)
  std::vector<Eigen::Vector3f> alpha_f_;         // per pin: α as float (scratch)
};

}  // namespace emalive::core::rig
