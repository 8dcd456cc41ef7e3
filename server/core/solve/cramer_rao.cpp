#include "server/core/solve/cramer_rao.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace emalive::core {

double positionCramerRaoBound_mm(const Ag500Model& model, const SensorPose& truth, double sigma, const Vec6& cf) {
  const Vec3 o = truth.axis.normalized();
  Mat66 J6;
  model.amplitudes(truth.p_mm, o, cf, J6);
  // Two unit directions perpendicular to the axis.
  const Vec3 helper = std::abs(o.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 b1 = o.cross(helper).normalized();
  const Vec3 b2 = o.cross(b1);
  Eigen::Matrix<double, 6, 5> J;
  J.leftCols<3>() = J6.leftCols<3>();
  J.col(3) = J6.rightCols<3>() * b1;
  J.col(4) = J6.rightCols<3>() * b2;
  const Eigen::Matrix<double, 5, 5> cov = (J.transpose() * J).inverse() * (sigma * sigma);
  return std::sqrt(cov.topLeftCorner<3, 3>().trace());
}

}  // namespace emalive::core
