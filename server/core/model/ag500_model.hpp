#pragma once
// The AG500 forward model (spec ag500.md §3): the six normalised amplitudes a 5-DOF sensor coil
// measures at a given position and axis, and their analytic derivatives.
//
// All in the Autokal frame, millimetres. The dipole field is rotation invariant, so the
// transmitter positions and axes are rotated into the Autokal frame once, and a sensor's
// amplitude for transmitter i is
//   A_i = CF_i * g_i * [ 3 (m_i·r)(r·o) / |r|^5 - (m_i·o) / |r|^3 ],   r = p - t_i (mm)
// with g_i = sign_i * (337.5 mm)^3 (the spec's K_i = RK^3 sign_i, with r in metres, is the same).
// The evaluation is inline and allocation-free: the solver calls it millions of times a second.
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "server/core/model/ag500_geometry.hpp"

namespace emalive::core {

using Mat66 = Eigen::Matrix<double, 6, 6>;
using Mat65 = Eigen::Matrix<double, 6, 5>;

class Ag500Model {
 public:
  explicit Ag500Model(T6Polarity polarity = T6Polarity::New);

  // Amplitudes of a sensor at p_mm with axis o (unit vector), calibration factors cf (per
  // transmitter; ones for an ideal device).
  Vec6 amplitudes(const Vec3& p_mm, const Vec3& o, const Vec6& cf = Vec6::Ones()) const {
    Vec6 a;
    for (int i = 0; i < kTransmitters; ++i) {
      const Vec3 r = p_mm - position_mm_[i];
      const double d2 = r.squaredNorm();
      const double inv_d = 1.0 / std::sqrt(d2);
      const double inv_d3 = inv_d * inv_d * inv_d;
      const double inv_d5 = inv_d3 * inv_d * inv_d;
      a[i] = cf[i] * gain_[i] * (3.0 * axis_[i].dot(r) * r.dot(o) * inv_d5 - axis_[i].dot(o) * inv_d3);
    }
    return a;
  }

  // Amplitudes and their Jacobian with respect to (x, y, z, ox, oy, oz): position in mm and the
  // axis components treated as free (the solver constrains the axis to the unit sphere itself).
  Vec6 amplitudes(const Vec3& p_mm, const Vec3& o, const Vec6& cf, Mat66& J) const {
    Vec6 a;
    for (int i = 0; i < kTransmitters; ++i) {
      const Vec3& m = axis_[i];
      const Vec3 r = p_mm - position_mm_[i];
      const double d2 = r.squaredNorm();
      const double inv_d = 1.0 / std::sqrt(d2);
      const double inv_d2 = inv_d * inv_d;
      const double inv_d3 = inv_d2 * inv_d;
      const double inv_d5 = inv_d3 * inv_d2;
      const double mr = m.dot(r), ro = r.dot(o), mo = m.dot(o);
      const double k = cf[i] * gain_[i];
      a[i] = k * (3.0 * mr * ro * inv_d5 - mo * inv_d3);
      // d/dr: 3 d^-5 (ro m + mr o) + (3 mo d^-5 - 15 mr ro d^-7) r
      const Vec3 dr = 3.0 * inv_d5 * (ro * m + mr * o) + (3.0 * mo * inv_d5 - 15.0 * mr * ro * inv_d5 * inv_d2) * r;
      // d/do: 3 mr d^-5 r - d^-3 m
      const Vec3 dov = 3.0 * mr * inv_d5 * r - inv_d3 * m;
      J.block<1, 3>(i, 0) = k * dr.transpose();
      J.block<1, 3>(i, 3) = k * dov.transpose();
    }
    return a;
  }

  // Jacobian with respect to (x, y, z mm, phi rad, theta rad), the file parametrisation.
  Mat65 jacobianSpherical(const Vec3& p_mm, double phi_rad, double theta_rad,
                          const Vec6& cf = Vec6::Ones()) const;

  T6Polarity polarity() const { return polarity_; }
  // Transmitter i's centre (mm) and unit axis in the Autokal frame.
  const Vec3& transmitterPosition_mm(int i) const { return position_mm_[i]; }
  const Vec3& transmitterAxis(int i) const { return axis_[i]; }

 private:
  T6Polarity polarity_;
  std::array<Vec3, kTransmitters> position_mm_;
  std::array<Vec3, kTransmitters> axis_;
  Vec6 gain_;
};

}  // namespace emalive::core
