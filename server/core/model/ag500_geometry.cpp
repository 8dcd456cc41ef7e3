#include "server/core/model/ag500_geometry.hpp"

#include <cassert>
#include <cmath>

namespace emalive::core {

Mat3 rotationTapadFromAutokal() {
  const double s3 = std::sqrt(3.0), s2 = std::sqrt(2.0), s6 = std::sqrt(6.0);
  Mat3 at;
  at << -1 / s3, -1 / s2, -1 / s6,  //
      1 / s3, -1 / s2, 1 / s6,      //
      -1 / s3, 0, 2 / s6;
  return at;
}

Vec3 transmitterCentreTapad(int transmitter) {
  static const std::array<Vec3, kTransmitters> c = {Vec3(0, 0, -1), Vec3(0, -1, 0), Vec3(-1, 0, 0),
                                                    Vec3(0, 0, 1),  Vec3(0, 1, 0),  Vec3(1, 0, 0)};
  assert(transmitter >= 0 && transmitter < kTransmitters);
  return c[transmitter];
}

Vec3 transmitterAxisTapad(int transmitter, T6Polarity polarity) {
  const double s = 1.0 / std::sqrt(2.0);
  switch (transmitter) {
    case 0: return Vec3(1, 0, 0);
    case 1: return Vec3(s, s, 0);
    case 2: return Vec3(0, 1, 0);
    case 3: return Vec3(0, s, s);
    case 4: return Vec3(0, 0, 1);
    default:
      assert(transmitter == 5);
      return Vec3(polarity == T6Polarity::New ? -s : s, 0, s);
  }
}

double transmitterGainSign(int transmitter) {
  static const std::array<double, kTransmitters> sign = {-1, +1, +1, -1, -1, +1};
  assert(transmitter >= 0 && transmitter < kTransmitters);
  return sign[transmitter];
}

}  // namespace emalive::core
