#include "server/core/model/orientation.hpp"
#include "protocol/math_constants.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core {

namespace {
constexpr double kDegPerRad = 180.0 / kPi;
}  // namespace

Eigen::Vector3d axisFromAngles_rad(double phi_rad, double theta_rad) {
  const double ct = std::cos(theta_rad);
  return {ct * std::cos(phi_rad), ct * std::sin(phi_rad), std::sin(theta_rad)};
}

Eigen::Vector3d axisFromAngles_deg(double phi_deg, double theta_deg) {
  return axisFromAngles_rad(phi_deg / kDegPerRad, theta_deg / kDegPerRad);
}

SphericalAngles_deg anglesFromAxis_deg(const Eigen::Vector3d& axis) {
  const double horizontal = std::hypot(axis.x(), axis.y());
  double phi = std::atan2(axis.y(), axis.x()) * kDegPerRad;
  if (phi <= -180.0) phi += 360.0;  // atan2 gives [-180, 180]; keep -180 < phi <= 180
  const double theta = std::atan2(axis.z(), horizontal) * kDegPerRad;
  return {phi, theta};
}

double angleBetween_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool unsigned_axes) {
  // atan2 of |a x b| and a.b is accurate for tiny angles, where acos of the dot product is not.
  double c = a.dot(b);
  if (unsigned_axes) c = std::abs(c);
  return std::atan2(a.cross(b).norm(), c) * kDegPerRad;
}

}  // namespace emalive::core
