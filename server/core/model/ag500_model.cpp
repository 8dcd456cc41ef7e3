#include "server/core/model/ag500_model.hpp"

#include <cmath>

#include "server/core/model/orientation.hpp"

namespace emalive::core {

Ag500Model::Ag500Model(T6Polarity polarity) : polarity_(polarity) {
  // p_tapad = AT p_autokal / 1000, so p_autokal = 1000 AT^T p_tapad (AT is orthonormal).
  const Mat3 autokal_from_tapad = rotationTapadFromAutokal().transpose();
  const double rk3 = kTransmitterRadius_mm * kTransmitterRadius_mm * kTransmitterRadius_mm;
  for (int i = 0; i < kTransmitters; ++i) {
    position_mm_[i] = autokal_from_tapad * (kTransmitterRadius_mm * transmitterCentreTapad(i));
    axis_[i] = autokal_from_tapad * transmitterAxisTapad(i, polarity);
    gain_[i] = transmitterGainSign(i) * rk3;
  }
}

Mat65 Ag500Model::jacobianSpherical(const Vec3& p_mm, double phi_rad, double theta_rad,
                                    const Vec6& cf) const {
  const Vec3 o = axisFromAngles_rad(phi_rad, theta_rad);
  Mat66 J;
  amplitudes(p_mm, o, cf, J);
  const double cp = std::cos(phi_rad), sp = std::sin(phi_rad);
  const double ct = std::cos(theta_rad), st = std::sin(theta_rad);
  const Vec3 do_dphi(-ct * sp, ct * cp, 0.0);
  const Vec3 do_dtheta(-st * cp, -st * sp, ct);
  Mat65 Js;
  Js.leftCols<3>() = J.leftCols<3>();
  Js.col(3) = J.rightCols<3>() * do_dphi;
  Js.col(4) = J.rightCols<3>() * do_dtheta;
  return Js;
}

}  // namespace emalive::core
