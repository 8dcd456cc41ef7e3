#include "server/core/rig/surface_point.hpp"
#include "server/core/geometry/closest_point_on_triangle.hpp"

#include <limits>

namespace emalive::core::rig {

SurfacePoint nearestSurfacePoint(const TriMesh& mesh, const Eigen::Vector3d& p) {
  SurfacePoint best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int t = 0; t < mesh.triangleCount(); ++t) {
    SurfacePoint s;
    s.triangle = t;
    for (int i = 0; i < 3; ++i) s.vertex[i] = mesh.triangles(i, t);
    const auto corner = [&](int i) { return Eigen::Vector3d(mesh.positions_mm.col(s.vertex[i]).cast<double>()); };
    s.weight = closestOnTriangle(p, corner(0), corner(1), corner(2)).barycentric;
    const double d = (s.on(mesh.positions_mm) - p).squaredNorm();
    if (d < best_d) best_d = d, best = s;
  }
  return best;
}

}  // namespace emalive::core::rig
