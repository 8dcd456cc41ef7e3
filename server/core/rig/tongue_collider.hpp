#pragma once
// TongueCollider: keeps the skinned tongue out of the palate/upper teeth (rigid with the head)
// and the mandible/lower teeth (rigid with the jaw), against their signed distance fields.
// Set-up allocates; apply() is allocation-free, O(vertices) for the look-ups plus O(contact
// region) for the rest.
//
// Per frame:
//  1. Every vertex is looked up in the head-frame field and, mapped by T_head_mandible⁻¹, in the
//     mandible-frame field (gradient rotated back); the nearer surface wins. Vertices farther
//     than margin + falloff are rejected by one grid read and never touched: they stay
//     bit-for-bit as skinned.
//  2. Smooth clamp of the push depth: the corrected distance is a C¹ soft maximum of (d, margin)
//        d' = d                             for d ≥ m + w
//        d' = m + (d − (m − w))² / (4w)     for m − w < d < m + w
//        d' = m                             for d ≤ m − w
//     (m = margin, w = falloff). The push a = d' − d ≥ 0 along the field's gradient is continuous
//     with a continuous derivative in d, so the rim of a contact patch bends in smoothly instead
//     of a flat facet meeting the free surface at a crease. Where the field bends (corners, near
//     a medial axis) one gradient step can fall short: up to 3 more re-samples at the moved
//     point step on towards the same target distance d' = f(d). Penetrating vertices end at
//     least at the margin (to the field's accuracy).
//  3. Propagation: `rings` passes carry decay × the displacement of a vertex to its 1-ring
//     neighbours when that moves them farther than their current displacement (a max). A vertex
//     with no push of its own takes the carried displacement; a contact vertex takes it plus
//     whatever it lacks of its own step-2 push along its own direction (the nearest displacement
//     meeting both), so it is never pushed less than step 2 requires, along its own direction,
//     and otherwise moves with its neighbour: where the push direction turns fast between
//     neighbours (round a sheet's rim, over a ridge) scaling a vertex's own displacement instead
//     would part them by more than the hard projection does. Moved so, a contact vertex meets
//     its own push only to first order; it is re-sampled where it goes and stepped on to its
//     step-2 target distance (up to 4 re-samples, as in step 2). Every vertex that moved
//     farther in a pass, a contact vertex too, carries on in the next. This spreads a deep contact
//     over a few rings with geometrically decaying displacement, the way soft tissue yields, so
//     neighbours of a strongly pushed vertex do not shear against it.
//  4. Normals of the moved vertices and of their 1-ring (whose faces changed) are corrected by
//     the change of their area-weighted face normal: n' = normalise(n_skin + n̂_after − n̂_before).
//     Untouched vertices keep the skinned normal exactly; on a smooth surface the correction
//     fades to zero at the rim of the moved region, so shading stays continuous.
#include "server/core/rig/signed_distance_field.hpp"
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace emalive::core::rig {

struct CollisionSettings {
  double margin_mm = 0.5;   // keep vertices at least this far outside
  double falloff_mm = 1.0;  // width of the smooth clamp (0 = hard projection)
  int rings = 2;            // propagation passes to 1-ring neighbours
  double ring_decay = 0.5;  // push fraction carried per ring, in [0, 1)
  // Contact the rest tongue already has is the rest shape, not a collision: a vertex that lies
  // within margin + falloff of (or inside) a rigid mesh in the rest pose gets its own smaller
  // margin and falloff, so the rest pose is left exactly as it is; a vertex outside at rest is
  // still never let in, one inside at rest is kept from going deeper. Real registrations touch
  // (or overlap) the teeth at rest, and the demo tongue's sides lie within 1.5 mm of the molars;
  // pushing them out at the bind pose would deform the rest shape and make the result jump with
  // tiny coil changes. Off: every vertex keeps `margin`.
  bool keep_rest_contact = true;
};

struct CollisionStats {
  int pushed_vertices = 0;           // vertices within margin + falloff (step 2)
  int moved_vertices = 0;            // including those moved only by propagation
  // Deepest a vertex went past what it may (the surface, or its rest depth with
  // keep_rest_contact), before correction; ≥ 0.
  float max_penetration_mm = 0.0f;
};

class TongueCollider {
 public:
  TongueCollider() = default;
  // head_field: mesh rigid with the head (head frame); mandible_field: mesh rigid with the jaw
  // (mandible frame = head frame at jaw angle 0). Either may be empty. `tongue` gives the
  // topology (triangles) and vertex count of the frames apply() gets.
  TongueCollider(const TriMesh& tongue, SignedDistanceField head_field,
                 SignedDistanceField mandible_field, const CollisionSettings& settings);

  // Corrects positions and normals (3 × vertexCount) in place. Allocation-free.
  CollisionStats apply(const Eigen::Isometry3d& T_head_mandible, Eigen::Matrix3Xf& positions_mm,
                       Eigen::Matrix3Xf& normals);

  const SignedDistanceField& headField() const { return head_; }
  const SignedDistanceField& mandibleField() const { return mandible_; }
  const CollisionSettings& settings() const { return settings_; }

 private:
  // Signed distance and unit push direction (head frame) of the nearer field; false when both
  // say "farther than margin + falloff".
  bool lookup(const Eigen::Vector3f& p, const Eigen::Matrix3f& R_mh, const Eigen::Vector3f& t_mh,
              const Eigen::Matrix3f& R_hm, float& d, Eigen::Vector3f& dir) const;
  float clampedPush(float d, float margin, float falloff) const;
  // Up to `steps` re-samples at p + disp, each stepping disp on along the gradient towards the
  // signed distance `target`.
  void reach(const Eigen::Vector3f& p, float target, int steps, const Eigen::Matrix3f& R_mh,
             const Eigen::Vector3f& t_mh, const Eigen::Matrix3f& R_hm, Eigen::Vector3f& disp) const;
  // Area-weighted normal (edge cross product) of triangle t at the corrected positions, or
  // before the correction (moved corners minus their displacement).
  Eigen::Vector3f faceNormal(int t, const Eigen::Matrix3Xf& pos, bool before) const;

  SignedDistanceField head_, mandible_;
  CollisionSettings settings_;
  int vertex_count_ = 0;
  Eigen::Matrix3Xi triangles_;
  std::vector<float> margin_, falloff_;  // per vertex: the settings', or lower (keep_rest_contact)
  std::vector<int> ring_start_, ring_;  // CSR: vertex → neighbouring vertices
  std::vector<int> face_start_, face_;  // CSR: vertex → incident triangles
  // Per-frame scratch, sized at set-up; reset after each frame over the touched entries only.
  std::vector<float> push_;               // |disp_| (mm) per vertex
  std::vector<Eigen::Vector3f> disp_;     // displacement per vertex
  std::vector<char> own_;                 // 1: own contact (step 2); 2: and it follows a neighbour
  std::vector<Eigen::Vector3f> own_disp_;  // its step-2 displacement (the least it must move)
  std::vector<float> target_;             // its step-2 target distance
  std::vector<char> mark_;                // 1 moved, 2 in the normal-update set, 4 in next_
  std::vector<int> moved_, frontier_, next_, normal_set_;
  // Step-4 scratch per triangle: the faces of the normal-update set, each evaluated once.
  std::vector<char> face_mark_;
  std::vector<int> face_set_;
  std::vector<Eigen::Vector3f> face_before_, face_after_;
};

}  // namespace emalive::core::rig
