#pragma once
// CoilPose: a 5-DOF sensor coil's position (mm) and unit axis, in whatever frame the context says
// (Autokal unless named otherwise). NaN components mean "missing" (a lost or failed sample).
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace emalive::core {

struct CoilPose {
  Eigen::Vector3d pos_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();

  bool valid() const { return pos_mm.allFinite() && axis.allFinite(); }
  static CoilPose missing() {
    const double n = std::numeric_limits<double>::quiet_NaN();
    return {Eigen::Vector3d::Constant(n), Eigen::Vector3d::Constant(n)};
  }
};

}  // namespace emalive::core
