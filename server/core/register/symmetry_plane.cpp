#include "server/core/register/symmetry_plane.hpp"
#include "protocol/math_constants.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace emalive::core::registration {

namespace {

using Eigen::Vector3d;

double trimmedMirrorRms(const std::vector<Vector3d>& samples, const SurfaceIndex& surface, const Plane& plane) {
  std::vector<double> d2;
  d2.reserve(samples.size());
  for (const Vector3d& p : samples) d2.push_back(std::pow(surface.closest(plane.reflect(p)).distance_mm, 2));
  const std::size_t keep = std::max<std::size_t>(1, d2.size() * 8 / 10);
  std::nth_element(d2.begin(), d2.begin() + static_cast<std::ptrdiff_t>(keep - 1), d2.end());
  double s = 0;
  for (std::size_t i = 0; i < keep; ++i) s += d2[i];
  return std::sqrt(s / double(keep));
}

Plane refine(const std::vector<Vector3d>& samples, const SurfaceIndex& surface, Plane plane, int iterations) {
  std::vector<Vector3d> mid(samples.size());
  std::vector<double> dist(samples.size());
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const SurfacePoint q = surface.closest(plane.reflect(samples[i]));
      mid[i] = 0.5 * (samples[i] + q.point);
      dist[i] = q.distance_mm;
    }
    std::vector<double> sorted = dist;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double cut = std::max(3.0 * sorted[sorted.size() / 2], 1e-3);
    Vector3d c = Vector3d::Zero();
    double wsum = 0;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (dist[i] <= cut) c += mid[i], wsum += 1;
    if (wsum < 3) break;
    c /= wsum;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (dist[i] <= cut) cov += (mid[i] - c) * (mid[i] - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Vector3d n = es.eigenvectors().col(0);
    if (n.dot(plane.normal) < 0) n = -n;
    const double change = std::acos(std::clamp(n.dot(plane.normal), -1.0, 1.0)) + std::abs(n.dot(c) - plane.offset_mm) * 1e-3;
    plane.normal = n;
    plane.offset_mm = n.dot(c);
    if (change < 1e-9) break;
  }
  return plane;
}

}  // namespace

SymmetryPlane estimateSymmetryPlane(const Eigen::Matrix3Xd& vertices, const SurfaceIndex& surface, int max_samples) {
  SymmetryPlane best;
  best.mirror_rms_mm = std::numeric_limits<double>::infinity();
  if (vertices.cols() < 3 || surface.empty()) return best;
  const Eigen::Index stride = std::max<Eigen::Index>(1, vertices.cols() / std::max(1, max_samples));
  std::vector<Vector3d> samples;
  for (Eigen::Index v = 0; v < vertices.cols(); v += stride) samples.push_back(vertices.col(v));
  const Vector3d centroid = vertices.rowwise().mean();
  const Eigen::Matrix3Xd centred = vertices.colwise() - centroid;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(centred * centred.transpose());
  const Eigen::Matrix3d axes = es.eigenvectors();
  // Coarse: every candidate a few iterations on a sparse subset; fine: the best three on all samples.
  std::vector<Vector3d> sparse;
  for (std::size_t i = 0; i < samples.size(); i += 3) sparse.push_back(samples[i]);
  std::vector<SymmetryPlane> coarse;
  for (int a = 0; a < 3; ++a) {
    for (int tilt = 0; tilt < 5; ++tilt) {
      Vector3d n = axes.col(a);
      if (tilt > 0) {
        const Vector3d about = axes.col((a + 1 + (tilt - 1) / 2) % 3);
        const double angle = (tilt % 2 ? 1.0 : -1.0) * 15.0 * kRadPerDeg;
        n = Eigen::AngleAxisd(angle, about) * n;
      }
      const Plane p = refine(sparse, surface, Plane{n, n.dot(centroid)}, 6);
      coarse.push_back({p, trimmedMirrorRms(sparse, surface, p)});
    }
  }
  std::sort(coarse.begin(), coarse.end(),
            [](const SymmetryPlane& x, const SymmetryPlane& y) { return x.mirror_rms_mm < y.mirror_rms_mm; });
  for (std::size_t c = 0; c < std::min<std::size_t>(3, coarse.size()); ++c) {
    const Plane p = refine(samples, surface, coarse[c].plane, 20);
    const double rms = trimmedMirrorRms(samples, surface, p);
    if (rms < best.mirror_rms_mm) best = {p, rms};
  }
  return best;
}

}  // namespace emalive::core::registration
