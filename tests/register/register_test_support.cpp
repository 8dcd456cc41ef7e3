#include "tests/register/register_test_support.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "server/core/register/surface_index.hpp"

namespace emalive::testing_register {

Eigen::Matrix3Xd toDouble(const Eigen::Matrix3Xf& m) { return m.cast<double>(); }

std::vector<Eigen::Vector3d> demoPalateMidline(const core::rig::TriMesh& maxilla, double x_front, double x_back,
                                               double spacing_mm) {
  // Probe straight up from below: the lowest hit of a vertical ray at (x, 0) among the
  // downward-facing triangles is the vault (the teeth are further out laterally).
  std::vector<Eigen::Vector3d> out;
  const Eigen::Matrix3Xd v = toDouble(maxilla.positions_mm);
  for (double x = x_front; x >= x_back - 1e-9; x -= spacing_mm) {
    double best_z = std::numeric_limits<double>::infinity();
    for (int t = 0; t < maxilla.triangleCount(); ++t) {
      const Eigen::Vector3d a = v.col(maxilla.triangles(0, t)), b = v.col(maxilla.triangles(1, t)),
                            c = v.col(maxilla.triangles(2, t));
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.z() >= 0) continue;  // faces up: not the vault's underside
      // Barycentric test of (x, 0) in the triangle's xy projection.
      const Eigen::Vector2d p(x, 0.0), A = a.head<2>(), B = b.head<2>(), C = c.head<2>();
      const double d = (B - A).x() * (C - A).y() - (B - A).y() * (C - A).x();
      if (std::abs(d) < 1e-12) continue;
      const double l1 = ((p - A).x() * (C - A).y() - (p - A).y() * (C - A).x()) / d;
      const double l2 = ((B - A).x() * (p - A).y() - (B - A).y() * (p - A).x()) / d;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      const double z = a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z());
      best_z = std::min(best_z, z);
    }
    if (std::isfinite(best_z)) out.push_back({x, 0.0, best_z});
  }
  return out;
}

core::rig::TriMesh transformed(const core::rig::TriMesh& mesh, const Eigen::Isometry3d& T) {
  core::rig::TriMesh out = mesh;
  out.positions_mm = (T * mesh.positions_mm.cast<double>()).cast<float>();
  if (mesh.normals.cols() > 0) out.normals = (T.linear() * mesh.normals.cast<double>()).cast<float>();
  return out;
}

core::rig::TriMesh subdivide(const core::rig::TriMesh& mesh) {
  std::map<std::pair<int, int>, int> mid;
  std::vector<Eigen::Vector3f> pos;
  for (int v = 0; v < mesh.vertexCount(); ++v) pos.push_back(mesh.positions_mm.col(v));
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    pos.push_back(0.5f * (pos[static_cast<std::size_t>(a)] + pos[static_cast<std::size_t>(b)]));
    const int id = static_cast<int>(pos.size()) - 1;
    mid.emplace(key, id);
    return id;
  };
  std::vector<Eigen::Vector3i> tris;
  for (int t = 0; t < mesh.triangleCount(); ++t) {
    const int a = mesh.triangles(0, t), b = mesh.triangles(1, t), c = mesh.triangles(2, t);
    const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    tris.push_back({a, ab, ca});
    tris.push_back({ab, b, bc});
    tris.push_back({ca, bc, c});
    tris.push_back({ab, bc, ca});
  }
  core::rig::TriMesh out;
  out.positions_mm.resize(3, static_cast<Eigen::Index>(pos.size()));
  for (std::size_t i = 0; i < pos.size(); ++i) out.positions_mm.col(static_cast<Eigen::Index>(i)) = pos[i];
  out.triangles.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t i = 0; i < tris.size(); ++i) out.triangles.col(static_cast<Eigen::Index>(i)) = tris[i];
  return out;
}

double rotationDeg(const Eigen::Isometry3d& T) {
  return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI;
}

}  // namespace emalive::testing_register
