#pragma once
// Small helpers to build closed procedural meshes from stacks of rings: rings of equal size,
// joined ring to ring, optionally closed by a pole vertex at either end. Used only to generate
// the demo assets (pure geometry, no I/O).
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>

#include <vector>

namespace emalive::core::rig::assets {

class MeshBuilder {
 public:
  // Appends a stack: rings[r] holds ring r's points (all rings the same size, ordered the same
  // way round). Poles (when given) close the first/last ring. Returns the first vertex index.
  int addRingStack(const std::vector<std::vector<Eigen::Vector3f>>& rings,
                   const Eigen::Vector3f* start_pole, const Eigen::Vector3f* end_pole,
                   bool closed_rings = true);
  // Appends a (rows × cols) grid sheet, rows along u, cols along v; not closed.
  int addGrid(const std::vector<std::vector<Eigen::Vector3f>>& rows);
  // Flips the triangles of the part starting at triangle `first_triangle` so that the part's
  // signed volume is positive (outward normals) — for closed parts.
  void orientOutward(int first_triangle);
  // Flips the triangles from first_triangle on so that their mean normal has a positive dot with
  // `direction` — for open sheets.
  void orientTowards(int first_triangle, const Eigen::Vector3f& direction);
  int triangleCount() const { return static_cast<int>(tris_.size()); }

  TriMesh build() const;  // with vertex normals

 private:
  std::vector<Eigen::Vector3f> verts_;
  std::vector<Eigen::Vector3i> tris_;
};

}  // namespace emalive::core::rig::assets
