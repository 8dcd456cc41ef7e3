#include "server/core/sim/head_drift.hpp"

#include <cmath>

#include "server/core/sim/prng.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::core {

namespace {
constexpr double kRadPerDeg = kTwoPi / 360.0;
}  // namespace

HeadDrift::HeadDrift(std::uint64_t seed, const Eigen::Vector3d& pivot_head_mm, double scale)
    : pivot_(pivot_head_mm) {
  Prng rng(seed);
  for (auto& axis : rot_)
    for (auto& w : axis) w = {scale * rng.uniform(0.5, 1.5), kTwoPi * rng.uniform(0.02, 0.2), rng.uniform(0, kTwoPi)};
  for (auto& axis : trans_)
    for (auto& w : axis) w = {scale * rng.uniform(0.5, 2.0), kTwoPi * rng.uniform(0.02, 0.2), rng.uniform(0, kTwoPi)};
}

double HeadDrift::eval(const Wave* w, double t) {
  double s = 0;
  for (int i = 0; i < 2; ++i) s += w[i].amp * (std::sin(w[i].omega * t + w[i].phase) - std::sin(w[i].phase));
  return s;
}

Eigen::Isometry3d HeadDrift::at(double t_s) const {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(eval(rot_[2], t_s) * kRadPerDeg, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(eval(rot_[1], t_s) * kRadPerDeg, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(eval(rot_[0], t_s) * kRadPerDeg, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d d(eval(trans_[0], t_s), eval(trans_[1], t_s), eval(trans_[2], t_s));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = pivot_ + d - R * pivot_;
  return T;
}

}  // namespace emalive::core
