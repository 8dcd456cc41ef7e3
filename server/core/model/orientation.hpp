#pragma once
// Sensor axis <-> file angles. Files store the axis as phi (azimuth in the x-y plane) and theta
// (elevation), degrees, MATLAB sph2cart convention: o = (cos t cos p, cos t sin p, sin t).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace emalive::core {

Eigen::Vector3d axisFromAngles_rad(double phi_rad, double theta_rad);
Eigen::Vector3d axisFromAngles_deg(double phi_deg, double theta_deg);

struct SphericalAngles_deg {
  double phi_deg;    // -180 < phi <= 180
  double theta_deg;  // -90 <= theta <= 90
};
// Angles of an axis (need not be unit length; must be non-zero), in the normalised ranges.
SphericalAngles_deg anglesFromAxis_deg(const Eigen::Vector3d& axis);

// Angle between two axes in degrees; with `unsigned_axes` an axis and its opposite count as equal
// (TAPADM sometimes stores the antipodal axis).
double angleBetween_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool unsigned_axes = false);

}  // namespace emalive::core
