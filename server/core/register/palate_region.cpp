#include "server/core/register/palate_region.hpp"
#include "protocol/math_constants.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace emalive::core::registration {

std::vector<int> selectPalateRegion(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
                                    const Plane& midsagittal, const Eigen::Vector3d& down,
                                    const PalateRegionOptions& options) {
  const double min_cos = std::cos(options.max_angle_deg * kRadPerDeg);
  std::vector<int> out;
  for (int t = 0; t < triangles.cols(); ++t) {
    const Eigen::Vector3d a = vertices.col(triangles(0, t)), b = vertices.col(triangles(1, t)),
                          c = vertices.col(triangles(2, t));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.norm();
    if (!(area2 > 1e-12)) continue;
    if (std::abs(midsagittal.signedDistance((a + b + c) / 3.0)) > options.band_mm) continue;
    if (n.dot(down) / area2 < min_cos) continue;
    out.push_back(t);
  }
  return out;
}

}  // namespace emalive::core::registration
