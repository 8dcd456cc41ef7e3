#include "server/core/register/rigid_icp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace emalive::core::registration {

namespace {

using Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kCostCapMm = 1.5;

// Row of one residual r = n . (p - q) linearised for a left update (omega, tau): dr = (p x n) . omega + n . tau.
void accumulate(const Vector3d& p, const Vector3d& n, double r, double w, Matrix6d& H, Vector6d& g) {
  Vector6d J;
  J << p.cross(n), n;
  H.noalias() += w * J * J.transpose();
  g.noalias() += w * r * J;
}

}  // namespace

IcpResult rigidIcp(const std::vector<Vector3d>& source, const SurfaceIndex& surface, const Eigen::Isometry3d& start,
                   const IcpOptions& o, const PlaneRows* plane_rows) {
  IcpResult res;
  res.S = start;
  const std::size_t n = source.size();
  res.distance_mm.assign(n, 0.0);
  res.weight.assign(n, 0.0);
  std::vector<SurfacePoint> match(n);
  std::vector<Vector3d> moved(n);
  double sigma = o.sigma_start_mm;
  auto matchAll = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      moved[i] = res.S * source[i];
      match[i] = surface.closest(moved[i]);
      res.distance_mm[i] = match[i].distance_mm;
    }
  };
  for (int it = 0; it < o.max_iterations; ++it) {
    matchAll();
    res.iterations = it + 1;
    if (it > 0) {
      const double schedule = o.sigma_start_mm * std::pow(o.sigma_decay, it);
      sigma = std::max(o.sigma_floor_mm, std::min(schedule, robustScale(res.distance_mm, o.sigma_floor_mm)));
    }
    const bool settled = sigma <= o.sigma_floor_mm || o.sigma_start_mm * std::pow(o.sigma_decay, it) <= sigma;
    Matrix6d H = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const double d = res.distance_mm[i];
      const double w = (match[i].triangle < 0 || d > o.max_match_mm) ? 0.0 : robustWeight(o.loss, d, sigma);
      res.weight[i] = w;
      if (w <= 0) continue;
      accumulate(moved[i], match[i].normal, match[i].normal.dot(moved[i] - match[i].point), w, H, g);
    }
    if (plane_rows) {
      for (const Vector3d& gk : plane_rows->points) {
        const Vector3d p = res.S * gk;
        accumulate(p, plane_rows->plane.normal, plane_rows->plane.signedDistance(p), o.plane_weight, H, g);
      }
    }
    const double damping = 1e-9 * H.trace() + 1e-12;
    H.diagonal().array() += damping;
    const Vector6d step = -H.ldlt().solve(g);
    if (!step.allFinite()) break;
    const Vector3d omega = step.head<3>(), tau = step.tail<3>();
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    if (omega.norm() > 0) delta.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
    delta.translation() = tau;
    res.S = delta * res.S;
    // Converged when the step is negligible and the scale has settled.
    if (settled && tau.norm() < o.converged_step_mm && omega.norm() * 100.0 < o.converged_step_mm) {
      res.converged = true;
      break;
    }
  }
  matchAll();
  res.sigma_mm = sigma;
  res.cost = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = res.distance_mm[i];
    res.weight[i] = (match[i].triangle < 0 || d > o.max_match_mm) ? 0.0 : robustWeight(o.loss, d, sigma);
    res.cost += std::min(d * d, kCostCapMm * kCostCapMm);
  }
  return res;
}

}  // namespace emalive::core::registration
