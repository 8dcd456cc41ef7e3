#pragma once
// A point on a triangle mesh's surface, carried by its triangle: three vertex indices and
// barycentric weights. Used to attach things to the tongue surface (coil pins, evaluation
// points) so that they follow the deformed mesh exactly, between vertices.
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>

#include <array>

namespace emalive::core::rig {

struct SurfacePoint {
  int triangle = -1;
  std::array<int, 3> vertex{};
  Eigen::Vector3d weight = Eigen::Vector3d::Zero();  // barycentric, sums to 1

  // The point on a mesh with these vertex positions (the rest mesh or a deformed frame).
  Eigen::Vector3d on(const Eigen::Matrix3Xf& positions) const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) p += weight[i] * positions.col(vertex[i]).cast<double>();
    return p;
  }
};

// The surface point of `mesh` nearest p (brute force over the triangles: set-up only).
// triangle = -1 when the mesh has none.
SurfacePoint nearestSurfacePoint(const TriMesh& mesh, const Eigen::Vector3d& p);

}  // namespace emalive::core::rig
