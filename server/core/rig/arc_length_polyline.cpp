#include "server/core/rig/arc_length_polyline.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core::rig {

void ArcLengthPolyline::reserve(int point_count, int resolution) {
  resolution_ = std::max(resolution, 1);
  const int samples = std::max(resolution_ * (point_count - 1), 2);
  points_.resize(3, samples);
  cumulative_.resize(samples);
}

void ArcLengthPolyline::rebuild(const NurbsCurve& curve) {
  const int samples = sampleCount();
  const double step = curve.uMax() / (samples - 1);
  cumulative_[0] = 0.0;
  for (int i = 0; i < samples; ++i) {
    points_.col(i) = curve.evaluate(i == samples - 1 ? curve.uMax() : i * step);
    if (i > 0) cumulative_[i] = cumulative_[i - 1] + (points_.col(i) - points_.col(i - 1)).norm();
  }
}

void ArcLengthPolyline::segmentAtFraction(double s, int& lo, double& t) const {
  const int samples = sampleCount();
  const double target = std::clamp(s, 0.0, 1.0) * length();
  const double* begin = cumulative_.data();
  // First sample whose cumulative length is >= target; the segment ends there.
  int hi = static_cast<int>(std::lower_bound(begin, begin + samples, target) - begin);
  hi = std::clamp(hi, 1, samples - 1);
  lo = hi - 1;
  const double seg = cumulative_[hi] - cumulative_[lo];
  t = seg > 0.0 ? std::clamp((target - cumulative_[lo]) / seg, 0.0, 1.0) : 0.0;
}

Eigen::Vector3d ArcLengthPolyline::pointAtFraction(double s) const {
  int lo;
  double t;
  segmentAtFraction(s, lo, t);
  return points_.col(lo) + t * (points_.col(lo + 1) - points_.col(lo));
}

Eigen::Vector3d ArcLengthPolyline::pointAtParameter(double t) const {
  const int samples = sampleCount();
  const double x = std::clamp(t, 0.0, 1.0) * (samples - 1);
  const int lo = std::min(static_cast<int>(x), samples - 2);
  return points_.col(lo) + (x - lo) * (points_.col(lo + 1) - points_.col(lo));
}

double ArcLengthPolyline::parameterAtFraction(double s) const {
  int lo;
  double t;
  segmentAtFraction(s, lo, t);
  return (lo + t) / (sampleCount() - 1);
}

// Parameter t >= 0 where a + t (b − a) leaves the sphere, for a inside the sphere.
static double exitParameter(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector3d f = a - c;
  const double qa = d.squaredNorm();
  if (qa <= 0.0) return 0.0;
  const double qb = 2.0 * f.dot(d);
  const double qc = f.squaredNorm() - r * r;
  const double disc = std::max(qb * qb - 4.0 * qa * qc, 0.0);
  return (-qb + std::sqrt(disc)) / (2.0 * qa);
}

int ArcLengthPolyline::leaveSphere(const Eigen::Vector3d& centre, double radius, int from_segment,
                                   Eigen::Vector3d& hit) const {
  const int last_segment = sampleCount() - 2;
  const double r2 = radius * radius;
  for (int s = std::clamp(from_segment, 0, last_segment); s <= last_segment; ++s) {
    if ((points_.col(s + 1) - centre).squaredNorm() >= r2) {
      const double t = std::clamp(exitParameter(points_.col(s), points_.col(s + 1), centre, radius),
                                  0.0, 1.0);
      hit = points_.col(s) + t * (points_.col(s + 1) - points_.col(s));
      return s;
    }
  }
  // The curve ends inside the sphere: extrapolate along the last segment.
  const Eigen::Vector3d a = points_.col(last_segment);
  const Eigen::Vector3d b = points_.col(last_segment + 1);
  const double t = exitParameter(a, b, centre, radius);
  hit = a + t * (b - a);
  return last_segment;
}

}  // namespace emalive::core::rig
