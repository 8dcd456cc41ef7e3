#include "server/core/rig/jaw_hinge.hpp"
#include "protocol/math_constants.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace emalive::core::rig {

double JawHinge::angleRad(const Eigen::Vector3d& bind_mm, const Eigen::Vector3d& now_mm) const {
  Eigen::Vector3d a = bind_mm - pivot_mm;
  Eigen::Vector3d b = now_mm - pivot_mm;
  a -= a.dot(axis) * axis;
  b -= b.dot(axis) * axis;
  return std::atan2(axis.dot(a.cross(b)), a.dot(b));
}

Eigen::Isometry3d JawHinge::transform(double angle_rad) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  t.translation() = pivot_mm - t.linear() * pivot_mm;
  return t;
}

JawHingeFit fitJawHinge(const std::vector<Eigen::Vector3d>& path_mm, double min_arc_deg) {
  JawHingeFit fit;
  const int n = static_cast<int>(path_mm.size());
  if (n < 3) {
    fit.message = "jaw hinge fit needs at least 3 jaw coil positions, got " + std::to_string(n);
    return fit;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : path_mm) mean += p;
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : path_mm) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // The path must bend above its out-of-plane noise, or the plane (and so the axis) is arbitrary.
  const Eigen::Vector3d lambda = eig.eigenvalues();
  if (!(lambda[1] > 4.0 * lambda[0]) || !(lambda[1] > 1e-18 * lambda[2])) {
    fit.message = "jaw coil path is (nearly) straight: its bend is not above its noise, so no "
                  "hinge plane and circle can be fitted";
    return fit;
  }
  Eigen::Vector3d axis = eig.eigenvectors().col(0);  // smallest spread: plane normal
  if (axis.y() < 0.0) axis = -axis;
  const Eigen::Vector3d e1 = eig.eigenvectors().col(2);
  const Eigen::Vector3d e2 = axis.cross(e1);
  // Plane coordinates.
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd rhs(n);
  std::vector<Eigen::Vector2d> q(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = path_mm[i] - mean;
    q[i] = {d.dot(e1), d.dot(e2)};
    a.row(i) << 2.0 * q[i].x(), 2.0 * q[i].y(), 1.0;
    rhs[i] = q[i].squaredNorm();
  }
  // Kåsa: x² + y² = 2 cx x + 2 cy y + (r² − c²).
  const Eigen::Vector3d sol = a.colPivHouseholderQr().solve(rhs);
  Eigen::Vector2d c(sol[0], sol[1]);
  double r2 = sol[2] + c.squaredNorm();
  if (!std::isfinite(r2) || r2 <= 0.0 || !c.allFinite()) {
    fit.message = "jaw coil path is (nearly) straight: no hinge circle fits";
    return fit;
  }
  double r = std::sqrt(r2);
  // Gauss–Newton on residuals |q − c| − r.
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d d = q[i] - c;
      const double dist = d.norm();
      if (dist < 1e-12) continue;
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      jtj += j * j.transpose();
      jtr += j * (dist - r);
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) break;
    c += step.head<2>();
    r += step[2];
    if (step.norm() < 1e-10) break;
  }
  double ss = 0.0, amin = 0.0, amax = 0.0;
  const Eigen::Vector2d ref = q[0] - c;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d d = q[i] - c;
    ss += std::pow(d.norm() - r, 2);
    const double ang = std::atan2(ref.x() * d.y() - ref.y() * d.x(), ref.dot(d));
    amin = std::min(amin, ang);
    amax = std::max(amax, ang);
  }
  fit.radius_mm = r;
  fit.rms_mm = std::sqrt(ss / n);
  fit.arc_deg = (amax - amin) * kDegPerRad;
  fit.hinge.pivot_mm = mean + c.x() * e1 + c.y() * e2;
  fit.hinge.axis = axis;
  if (!std::isfinite(r) || fit.arc_deg < min_arc_deg) {
    fit.message = "jaw coil path spans " + std::to_string(fit.arc_deg) +
                  " deg about the fitted pivot, need at least " + std::to_string(min_arc_deg) +
                  " deg of jaw opening to fit a hinge";
    return fit;
  }
  fit.ok = true;
  return fit;
}

}  // namespace emalive::core::rig
