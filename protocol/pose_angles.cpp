#include "protocol/pose_angles.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::protocol {

Vec3 axisFromAngles(double phi_deg, double theta_deg) {
  const double ph = phi_deg / kDegPerRad, th = theta_deg / kDegPerRad;
  return {std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th)};
}

void anglesFromAxis(const Vec3& a, double& phi_deg, double& theta_deg) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  phi_deg = std::atan2(a[1], a[0]) * kDegPerRad;
  theta_deg = std::asin(std::clamp(a[2] / n, -1.0, 1.0)) * kDegPerRad;
}

Vec3 rotateLocalAxis(const QuatWxyz& q_in, int k) {
  const double n = std::sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
  const double w = q_in[0] / n, x = q_in[1] / n, y = q_in[2] / n, z = q_in[3] / n;
  // Column k of the rotation matrix of (w, x, y, z).
  switch (k) {
    case 0: return {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
    case 1: return {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
    default: return {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  }
}

QuatWxyz quaternionFromZAxis(const Vec3& a_in) {
  const double n = std::sqrt(a_in[0] * a_in[0] + a_in[1] * a_in[1] + a_in[2] * a_in[2]);
  const Vec3 a = {a_in[0] / n, a_in[1] / n, a_in[2] / n};
  // q = (1 + z.a, z x a) normalised; z x a = (-a_y, a_x, 0). Opposite to z: 180 deg about x.
  const double w = 1.0 + a[2];
  if (w < 1e-12) return {0.0, 1.0, 0.0, 0.0};
  const double m = std::sqrt(w * w + a[1] * a[1] + a[0] * a[0]);
  return {w / m, -a[1] / m, a[0] / m, 0.0};
}

}  // namespace emalive::protocol
