#pragma once
// Blender's spline IK (armature_update.c, 2.91+) on an arc-length parametrised tessellation,
// root to tip:
// - FitCurve ("Fit Curve" Y scale): bone i spans the arc-length fractions [s_i, s_i+1] of the
//   curve, so the chain stretches with the curve.
// - KeepLength ("None" Y scale): head_0 = curve start, then each tail is where the polyline leaves
//   the sphere of the bone's rest length about its head; the chain may fall short of or overrun
//   the curve end. Overrun as Blender: the tail is found on the last segment's line extended,
//   the bone that crosses the end turns (and scales) only by the share (1 − s_head)/(s_tail −
//   s_head) of it still on the curve (s = arc-length fraction, > 1 past the end), and bones
//   starting past the end follow their parent rigidly.
// Rotation: the shortest arc from the bone's inherited Y axis onto the new direction; roll is
// inherited from the parent's change (curve tilt is not used). Y scale = |tail − head| / L_i; X/Z
// scale by XzScaleMode. Joint fractions s_i are even divisions or cumulative rest-length fractions.
#include "server/core/rig/arc_length_polyline.hpp"

#include <Eigen/Core>

#include <string_view>
#include <optional>
#include <vector>

namespace emalive::core::rig {

enum class StretchMode { FitCurve, KeepLength };
enum class XzScaleMode { None, Original, Inverse, VolumePreserving };

std::string_view stretchModeName(StretchMode m);                   // "fit_curve", "keep_length"
std::optional<StretchMode> stretchModeFromName(std::string_view n);
std::string_view xzScaleModeName(XzScaleMode m);  // "none", "original", "inverse", "volume_preserving"
std::optional<XzScaleMode> xzScaleModeFromName(std::string_view n);

struct ChainSettings {
  int bone_count = 8;
  StretchMode stretch = StretchMode::FitCurve;
  XzScaleMode xz_scale = XzScaleMode::None;
  double bulge = 1.0;           // exponent of the volume-preserving mode
  bool even_divisions = true;   // joint fractions j/N, else cumulative rest lengths / total
  // Not Blender (false = Blender): FitCurve joints at fixed curve parameters (each rest joint's
  // parameter on the tessellation) instead of arc-length fractions. A joint then follows the
  // curve point the hooks move, so a stretch between two coils does not shift the joints under
  // the others (Blender spreads it over the whole chain). Needs bindCurveParameters().
  bool curve_parameter_joints = false;
};

// A bone's pose (or rest) in the head frame: axes are the columns of `rotation` (Y along the
// bone, head → tail), `scale` multiplies the X, Y, Z axes.
struct BonePose {
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  Eigen::Vector3d tail = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

// Rotation taking unit vector `from` onto unit vector `to` by the smallest angle (Blender's
// damped-track construction, with its fallback axis when they are (anti)parallel).
Eigen::Matrix3d shortestArc(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

class SplineIkChain {
 public:
  SplineIkChain() = default;
  // Rest chain: joints (bone_count + 1 points, root → tip) and the lateral direction the bones'
  // X axes point to (projected off each bone's Y axis). Throws RigError on zero-length bones.
  SplineIkChain(const Eigen::Matrix3Xd& rest_joints, const Eigen::Vector3d& lateral,
                const ChainSettings& settings);

  int boneCount() const { return static_cast<int>(rest_.size()); }
  const std::vector<BonePose>& rest() const { return rest_; }
  const ChainSettings& settings() const { return settings_; }
  double restLength(int i) const { return lengths_[i]; }
  // Joint fraction s_i (i = 0..bone_count) of the curve's arc length.
  double jointFraction(int i) const { return fractions_[i]; }

  // Poses the chain on `curve`; out must hold boneCount() entries. Allocation-free.
  void solve(const ArcLengthPolyline& curve, BonePose* out) const;
  // For curve_parameter_joints: records the joints' parameters on the rest tessellation.
  void bindCurveParameters(const ArcLengthPolyline& rest);

 private:
  ChainSettings settings_;
  std::vector<BonePose> rest_;
  std::vector<double> lengths_;
  std::vector<double> fractions_;
  std::vector<double> parameters_;  // curve_parameter_joints: joint i at pointAtParameter(p_i)
  double total_length_ = 0.0;
};

// Joints at even arc-length fractions j/N of the curve (the natural rest chain for a rig).
Eigen::Matrix3Xd evenJointsOnCurve(const ArcLengthPolyline& curve, int bone_count);

}  // namespace emalive::core::rig
