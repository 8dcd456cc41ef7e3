#pragma once
// The tessellated curve Blender's spline IK works on: the NURBS sampled at evenly spaced
// parameters (resolution × (n − 1) points for n control points, as Blender's makeCurve), with
// cumulative chord lengths so that a point can be found by its arc-length fraction (binary
// search, then linear interpolation within the segment). Storage is sized once by reserve();
// rebuild() then never allocates.
#include "server/core/rig/nurbs_curve.hpp"

#include <Eigen/Core>

namespace emalive::core::rig {

class ArcLengthPolyline {
 public:
  // Sizes the buffers for a curve with point_count control points.
  void reserve(int point_count, int resolution);
  // Samples `curve` (same point count as reserved). Allocation-free.
  void rebuild(const NurbsCurve& curve);

  int sampleCount() const { return static_cast<int>(points_.cols()); }
  const Eigen::Matrix3Xd& points() const { return points_; }
  double length() const { return cumulative_[cumulative_.size() - 1]; }
  // Cumulative length at sample i.
  double lengthAt(int i) const { return cumulative_[i]; }

  // Point at arc-length fraction s in [0, 1] (clamped).
  Eigen::Vector3d pointAtFraction(double s) const;
  // The tessellation is uniform in the NURBS parameter u, so t = u / uMax in [0, 1] addresses it
  // directly: the point at t (linear between samples), and the t of arc-length fraction s.
  Eigen::Vector3d pointAtParameter(double t) const;
  double parameterAtFraction(double s) const;
  // First point past `from_segment` where the polyline leaves the sphere (centre, radius), walking
  // from the start of segment from_segment towards the end. Returns the segment index of the hit;
  // if the polyline ends inside the sphere, extends its last segment as a straight line (the
  // chain overruns the curve) and returns sampleCount() − 2.
  int leaveSphere(const Eigen::Vector3d& centre, double radius, int from_segment,
                  Eigen::Vector3d& hit) const;
  // Arc-length fraction of a point on the line of `segment` (as leaveSphere returns it): the
  // length up to the segment's start plus the distance from there, over the total length; above
  // 1 for a point extrapolated past the end (Blender's position_tail_on_spline).
  double fractionOnSegment(int segment, const Eigen::Vector3d& p) const {
    const double len = length();
    return len > 0.0 ? (cumulative_[segment] + (p - points_.col(segment)).norm()) / len : 0.0;
  }

 private:
  // The sample segment [lo, lo + 1] holding arc-length fraction s, and the position t ∈ [0, 1]
  // on it (shared by pointAtFraction and parameterAtFraction).
  void segmentAtFraction(double s, int& lo, double& t) const;
  int resolution_ = 12;
  Eigen::Matrix3Xd points_;
  Eigen::VectorXd cumulative_;
};

}  // namespace emalive::core::rig
