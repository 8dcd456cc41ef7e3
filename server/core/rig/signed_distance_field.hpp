#pragma once
// SignedDistanceField: the signed distance (mm, negative inside) to a rigid triangle mesh,
// sampled once on a regular grid and looked up per point by trilinear interpolation, with the
// interpolant's analytic gradient. Set-up only allocates; lookups are const, allocation-free and
// thread-safe.
//
// Build (set-up, not real-time). Dental scans and our demo assets are unions of overlapping
// closed shells (teeth sunk into a gum ridge) plus open sheets (a palate surface, a cast scan
// with no back), so the mesh is split into connected components; a component whose every edge
// has exactly two faces is "closed", else "open".
//  1. Inside masks. Closed component: exact ray parity along the grid's x lines (each triangle
//     rasterised onto the lines its y-z projection covers; crossings sorted per line); parity
//     needs no orientation. Open sheet: the solid behind it — a node is inside when the closest
//     feature (face, edge, vertex) of the sheet's closest triangle has it behind, by that
//     feature's angle-weighted pseudo-normal (Baerentzen & Aanaes 2005; behind = against the
//     outward normals); a closest feature on the sheet's rim counts as outside, so the space
//     beyond a rim is free rather than an infinite extrusion of the sheet. (A winding-number
//     threshold was the alternative; for an open sheet it is ~1/2 right at the surface.)
//  2. The union's surface: triangle parts inside another component's solid (a tooth root in
//     the gum, a sheet's rim tucked into the ridge, the ridge's wall above the palate sheet) are
//     not surface: a closest point there (nearest node's masks) does not count, and triangles
//     with all three vertices there are dropped.
//  3. Distances to that surface: exact point-triangle distances in a band of ~2 voxels about
//     every triangle, then closest-triangle propagation by fast sweeping (Bridson's
//     makelevelset3 scheme), so far nodes still get the distance to a nearby triangle.
//  4. Sign: negative where any mask of step 1 says inside.
//  Orientation: faces counter-clockwise seen from outside (outward normals), as TriMesh.
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>

#include <atomic>
#include <string>
#include <vector>

namespace emalive::core::rig {

struct SdfOptions {
  double voxel_mm = 1.0;    // grid spacing
  double padding_mm = 6.0;  // grid box = mesh bounding box grown by this, ...
  // ... clipped to this box when it is non-empty (min ≤ max): the region the tongue can reach.
  Eigen::Vector3d clip_min_mm = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d clip_max_mm = Eigen::Vector3d::Constant(-1.0);
  long max_nodes = 8L << 20;  // a larger grid is a set-up error (voxel too fine)
  // When non-null and set (by another thread), the build stops soon with RigError("... cancelled").
  const std::atomic<bool>* cancel = nullptr;
};

class SignedDistanceField {
 public:
  SignedDistanceField() = default;  // empty: every lookup says "outside the grid"
  // Throws RigError: no (non-degenerate) triangle, voxel_mm not > 0, grid too large, or an
  // empty grid box (clip box misses the mesh).
  SignedDistanceField(const TriMesh& mesh, const SdfOptions& options);

  bool empty() const { return values_.empty(); }
  // Trilinear distance and its gradient at p (mesh frame, mm). False (nothing written) when p
  // lies outside the grid box: such points are at least ~padding_mm from the mesh.
  bool sample(const Eigen::Vector3f& p, float& distance_mm, Eigen::Vector3f& gradient) const;
  // Fast rejection: true when p is outside the grid or certainly farther than threshold_mm
  // (nearest node's distance minus the half-diagonal of a cell, distance being 1-Lipschitz).
  bool fartherThan(const Eigen::Vector3f& p, float threshold_mm) const;

  const Eigen::Vector3f& originMm() const { return origin_; }
  float voxelMm() const { return voxel_; }
  Eigen::Vector3i dims() const { return {nx_, ny_, nz_}; }
  float nodeValue(int i, int j, int k) const { return values_[index(i, j, k)]; }
  // Set-up statistics (for reports and tests).
  int componentCount() const { return components_; }
  int closedComponentCount() const { return closed_components_; }
  int buriedTriangleCount() const { return buried_triangles_; }

 private:
  long index(int i, int j, int k) const { return (static_cast<long>(k) * ny_ + j) * nx_ + i; }
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float voxel_ = 1.0f, inv_voxel_ = 1.0f, cell_diagonal_ = 0.0f;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> values_;
  int components_ = 0, closed_components_ = 0, buried_triangles_ = 0;
};

}  // namespace emalive::core::rig
