#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Geometry>

namespace emalive::core::rig {

Eigen::Matrix3Xf vertexNormals(const Eigen::Matrix3Xf& positions,
                               const Eigen::Matrix3Xi& triangles) {
  Eigen::Matrix3Xf n = Eigen::Matrix3Xf::Zero(3, positions.cols());
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const int a = triangles(0, t), b = triangles(1, t), c = triangles(2, t);
    const Eigen::Vector3f fn =
        (positions.col(b) - positions.col(a)).cross(positions.col(c) - positions.col(a));
    n.col(a) += fn;
    n.col(b) += fn;
    n.col(c) += fn;
  }
  for (Eigen::Index v = 0; v < n.cols(); ++v) {
    const float len = n.col(v).norm();
    n.col(v) = len > 0.0f ? Eigen::Vector3f(n.col(v) / len) : Eigen::Vector3f::UnitZ();
  }
  return n;
}

std::string checkMesh(const TriMesh& mesh, const std::string& name) {
  const int n = mesh.vertexCount();
  if (n == 0) return name + " mesh has no vertices";
  for (int v = 0; v < n; ++v)
    if (!mesh.positions_mm.col(v).allFinite())
      return name + " mesh vertex " + std::to_string(v) + " is not finite";
  if (mesh.normals.cols() != 0 && mesh.normals.cols() != n)
    return name + " mesh has " + std::to_string(mesh.normals.cols()) + " normals for " +
           std::to_string(n) + " vertices";
  for (int t = 0; t < mesh.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles(k, t) < 0 || mesh.triangles(k, t) >= n)
        return name + " mesh triangle " + std::to_string(t) + " refers to vertex " +
               std::to_string(mesh.triangles(k, t)) + " of " + std::to_string(n);
  return {};
}

}  // namespace emalive::core::rig
