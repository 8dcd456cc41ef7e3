#pragma once
// Shared pieces of the registration tests: the demo maxilla's palate midline as a contour, rigid
// motions of meshes, and a midpoint subdivision to make big meshes.
#include <Eigen/Geometry>
#include <vector>

#include "server/core/rig/tri_mesh.hpp"

namespace emalive::testing_register {

// The demo maxilla's palate vault midline (y = 0), sampled every `spacing_mm` over x in
// [x_front, x_back] (x_front > x_back), as the closest points of the mesh's palate surface to
// vertical probes: points on the surface itself.
std::vector<Eigen::Vector3d> demoPalateMidline(const core::rig::TriMesh& maxilla, double x_front = -6.0,
                                               double x_back = -40.0, double spacing_mm = 1.0);

Eigen::Matrix3Xd toDouble(const Eigen::Matrix3Xf& m);
core::rig::TriMesh transformed(const core::rig::TriMesh& mesh, const Eigen::Isometry3d& T);
// Each triangle split into four (shared edge midpoints): vertices ~x4.
core::rig::TriMesh subdivide(const core::rig::TriMesh& mesh);

// Rotation angle (deg) of a rigid transform.
double rotationDeg(const Eigen::Isometry3d& T);

}  // namespace emalive::testing_register
