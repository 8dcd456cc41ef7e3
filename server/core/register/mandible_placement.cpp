#include "server/core/register/mandible_placement.hpp"
#include "protocol/math_constants.hpp"

#include <cmath>
#include <limits>

namespace emalive::core::registration {

using Eigen::Vector3d;

MandiblePlacement placeMandible(const Eigen::Matrix3Xd& vertices, const Eigen::Isometry3d& T_occlusion,
                                const std::optional<Vector3d>& jaw_coil, const Vector3d& pivot,
                                const Vector3d& axis_in, const MandiblePlacementOptions& o) {
  MandiblePlacement out;
  out.T_head_mesh = T_occlusion;
  // Lower incisal edge: the highest midline vertex in the front of the arch (the rami and condyles
  // are far off the midline; the symphysis is below the incisors).
  double x_max = -std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < vertices.cols(); ++v) {
    const Vector3d p = T_occlusion * Vector3d(vertices.col(v));
    if (std::abs(p.y()) <= o.midline_band_mm) x_max = std::max(x_max, p.x());
  }
  double z_best = -std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < vertices.cols(); ++v) {
    const Vector3d p = T_occlusion * Vector3d(vertices.col(v));
    if (std::abs(p.y()) <= o.midline_band_mm && p.x() >= x_max - o.front_mm && p.z() > z_best) {
      z_best = p.z();
      out.incisal_edge_mm = p;
      out.found_edge = true;
    }
  }
  // The central incisors sit either side of the midline: take the edge on the midsagittal plane
  // (y = 0 of the head frame).
  out.incisal_edge_mm.y() = 0.0;
  if (!out.found_edge || !jaw_coil || !(axis_in.norm() > 0)) return out;
  const Vector3d axis = axis_in.normalized();
  const Vector3d site = out.incisal_edge_mm + o.coil_offset_mm;
  auto planar = [&](const Vector3d& p) {
    const Vector3d r = p - pivot;
    return Vector3d(r - r.dot(axis) * axis);
  };
  const Vector3d a = planar(site), b = planar(*jaw_coil);
  const double angle = std::atan2(axis.dot(a.cross(b)), a.dot(b));
  Eigen::Isometry3d hinge = Eigen::Isometry3d::Identity();
  hinge.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  hinge.translation() = pivot - hinge.linear() * pivot;
  out.T_head_mesh = hinge * T_occlusion;
  out.incisal_edge_mm = hinge * out.incisal_edge_mm;
  out.hinge_angle_deg = angle * kDegPerRad;
  out.coil_residual_mm = (hinge * site - *jaw_coil).norm();
  return out;
}

}  // namespace emalive::core::registration
