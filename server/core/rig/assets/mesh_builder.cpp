#include "server/core/rig/assets/mesh_builder.hpp"

#include <Eigen/Geometry>

namespace emalive::core::rig::assets {

int MeshBuilder::addRingStack(const std::vector<std::vector<Eigen::Vector3f>>& rings,
                              const Eigen::Vector3f* start_pole, const Eigen::Vector3f* end_pole,
                              bool closed_rings) {
  const int first = static_cast<int>(verts_.size());
  const int m = static_cast<int>(rings.front().size());
  const int nr = static_cast<int>(rings.size());
  for (const auto& ring : rings) verts_.insert(verts_.end(), ring.begin(), ring.end());
  auto at = [&](int r, int k) { return first + r * m + (k % m); };
  const int kmax = closed_rings ? m : m - 1;
  for (int r = 0; r + 1 < nr; ++r)
    for (int k = 0; k < kmax; ++k) {
      tris_.push_back({at(r, k), at(r + 1, k), at(r + 1, k + 1)});
      tris_.push_back({at(r, k), at(r + 1, k + 1), at(r, k + 1)});
    }
  if (start_pole) {
    const int p = static_cast<int>(verts_.size());
    verts_.push_back(*start_pole);
    for (int k = 0; k < kmax; ++k) tris_.push_back({p, at(0, k), at(0, k + 1)});
  }
  if (end_pole) {
    const int p = static_cast<int>(verts_.size());
    verts_.push_back(*end_pole);
    for (int k = 0; k < kmax; ++k) tris_.push_back({p, at(nr - 1, k + 1), at(nr - 1, k)});
  }
  return first;
}

int MeshBuilder::addGrid(const std::vector<std::vector<Eigen::Vector3f>>& rows) {
  return addRingStack(rows, nullptr, nullptr, false);
}

void MeshBuilder::orientOutward(int first_triangle) {
  double vol = 0.0;
  for (std::size_t t = first_triangle; t < tris_.size(); ++t) {
    const auto& i = tris_[t];
    vol += verts_[i[0]].cast<double>().dot(
        verts_[i[1]].cast<double>().cross(verts_[i[2]].cast<double>()));
  }
  if (vol < 0.0)
    for (std::size_t t = first_triangle; t < tris_.size(); ++t) std::swap(tris_[t][1], tris_[t][2]);
}

void MeshBuilder::orientTowards(int first_triangle, const Eigen::Vector3f& direction) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (std::size_t t = first_triangle; t < tris_.size(); ++t) {
    const auto& i = tris_[t];
    sum += (verts_[i[1]] - verts_[i[0]]).cross(verts_[i[2]] - verts_[i[0]]);
  }
  if (sum.dot(direction) < 0.0f)
    for (std::size_t t = first_triangle; t < tris_.size(); ++t) std::swap(tris_[t][1], tris_[t][2]);
}

TriMesh MeshBuilder::build() const {
  TriMesh mesh;
  mesh.positions_mm.resize(3, verts_.size());
  for (std::size_t v = 0; v < verts_.size(); ++v) mesh.positions_mm.col(v) = verts_[v];
  mesh.triangles.resize(3, tris_.size());
  for (std::size_t t = 0; t < tris_.size(); ++t) mesh.triangles.col(t) = tris_[t];
  mesh.normals = vertexNormals(mesh.positions_mm, mesh.triangles);
  return mesh;
}

}  // namespace emalive::core::rig::assets
