#pragma once
// SurfaceIndex: closest point on a triangle surface (a subset of a mesh's triangles), for ICP
// correspondences and the mirror fit of the symmetry plane.
//
// Method: a k-d tree (nanoflann) over the vertices of the indexed triangles; a query takes the
// `neighbours` nearest vertices and returns the exact closest point over every triangle incident
// to them. That is exact whenever one of those vertices belongs to the closest triangle, which
// holds for the fairly even triangles of scans and decimated meshes (the closest triangle of a
// point near the surface has a vertex among the nearest few).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "server/core/geometry/closest_point_on_triangle.hpp"

namespace emalive::core::registration {

struct SurfacePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // closest point on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // unit normal of its triangle (CCW = front)
  int triangle = -1;                                 // index into the mesh's triangles; -1: none
  double distance_mm = 0;
};

// core::closestPointOnTriangle (server/core/geometry/closest_point_on_triangle.hpp), here too.
using core::closestPointOnTriangle;

class SurfaceIndex {
 public:
  // `triangles`: indices into `vertices` of the triangles to index (all when `subset` is empty,
  // else the listed triangle indices). Degenerate (zero-area) triangles are skipped.
  SurfaceIndex(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
               const std::vector<int>& subset = {}, int neighbours = 6);
  ~SurfaceIndex();
  SurfaceIndex(SurfaceIndex&&) noexcept;
  SurfaceIndex& operator=(SurfaceIndex&&) noexcept;

  bool empty() const;
  int triangleCount() const;  // indexed (non-degenerate) triangles
  SurfacePoint closest(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace emalive::core::registration
