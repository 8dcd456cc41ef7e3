#pragma once
// The rig's mesh: positions (mm, head frame), optional per-vertex normals, triangles.
#include <Eigen/Core>

#include <string>

namespace emalive::core::rig {

struct TriMesh {
  Eigen::Matrix3Xf positions_mm;
  Eigen::Matrix3Xf normals;  // empty or one unit normal per vertex
  Eigen::Matrix3Xi triangles;

  int vertexCount() const { return static_cast<int>(positions_mm.cols()); }
  int triangleCount() const { return static_cast<int>(triangles.cols()); }
};

// Area-weighted vertex normals of the triangles (counter-clockwise = outward); vertices on no
// triangle get (0, 0, 1).
Eigen::Matrix3Xf vertexNormals(const Eigen::Matrix3Xf& positions, const Eigen::Matrix3Xi& triangles);

// Empty when every triangle index is in range and positions are finite, else what is wrong.
std::string checkMesh(const TriMesh& mesh, const std::string& name);

}  // namespace emalive::core::rig
