#include "server/core/rig/spline_ik.hpp"

#include "server/core/rig/rig_error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace emalive::core::rig {

namespace {
constexpr std::array<std::pair<StretchMode, std::string_view>, 2> kStretch{{
    {StretchMode::FitCurve, "fit_curve"}, {StretchMode::KeepLength, "keep_length"}}};
constexpr std::array<std::pair<XzScaleMode, std::string_view>, 4> kXz{{
    {XzScaleMode::None, "none"},
    {XzScaleMode::Original, "original"},
    {XzScaleMode::Inverse, "inverse"},
    {XzScaleMode::VolumePreserving, "volume_preserving"}}};
}  // namespace

std::string_view stretchModeName(StretchMode m) {
  for (const auto& [v, n] : kStretch)
    if (v == m) return n;
  return "fit_curve";
}
std::optional<StretchMode> stretchModeFromName(std::string_view name) {
  for (const auto& [v, n] : kStretch)
    if (n == name) return v;
  return std::nullopt;
}
std::string_view xzScaleModeName(XzScaleMode m) {
  for (const auto& [v, n] : kXz)
    if (v == m) return n;
  return "none";
}
std::optional<XzScaleMode> xzScaleModeFromName(std::string_view name) {
  for (const auto& [v, n] : kXz)
    if (n == name) return v;
  return std::nullopt;
}

Eigen::Matrix3d shortestArc(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  Eigen::Vector3d axis = from.cross(to);
  const double norm = axis.norm();
  if (norm < 1e-12) {
    if (from.dot(to) > 0.0) return Eigen::Matrix3d::Identity();
    // Antiparallel: rotate about an axis built from the second-largest component (Blender).
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::abs(to[a]) > std::abs(to[b]); });
    Eigen::Vector3d tmp = Eigen::Vector3d::Zero();
    tmp[order[1]] = 1.0;
    axis = tmp.cross(to).normalized();
  } else {
    axis /= norm;
  }
  const double angle = std::acos(std::clamp(from.dot(to), -1.0, 1.0));
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

SplineIkChain::SplineIkChain(const Eigen::Matrix3Xd& rest_joints, const Eigen::Vector3d& lateral,
                             const ChainSettings& settings)
    : settings_(settings) {
  const int bones = static_cast<int>(rest_joints.cols()) - 1;
  if (bones < 1) throw RigError("spline IK chain needs at least one bone");
  rest_.resize(bones);
  lengths_.resize(bones);
  fractions_.resize(bones + 1);
  total_length_ = 0.0;
  for (int i = 0; i < bones; ++i) {
    BonePose& b = rest_[i];
    b.head = rest_joints.col(i);
    b.tail = rest_joints.col(i + 1);
    lengths_[i] = (b.tail - b.head).norm();
    if (!(lengths_[i] > 1e-9))
      throw RigError("spline IK bone " + std::to_string(i) + " has zero rest length");
    total_length_ += lengths_[i];
    const Eigen::Vector3d y = (b.tail - b.head) / lengths_[i];
    Eigen::Vector3d x = lateral - lateral.dot(y) * y;
    if (x.norm() < 1e-9) x = y.unitOrthogonal();
    x.normalize();
    b.rotation.col(0) = x;
    b.rotation.col(1) = y;
    b.rotation.col(2) = x.cross(y);
  }
  fractions_[0] = 0.0;
  double acc = 0.0;
  for (int i = 0; i < bones; ++i) {
    acc += lengths_[i];
    fractions_[i + 1] = settings_.even_divisions ? double(i + 1) / bones : acc / total_length_;
  }
  fractions_[bones] = 1.0;
}

void SplineIkChain::solve(const ArcLengthPolyline& curve, BonePose* out) const {
  const int bones = boneCount();
  const bool fit = settings_.stretch == StretchMode::FitCurve;
  Eigen::Matrix3d inherited = Eigen::Matrix3d::Identity();  // rotation change of the parents
  Eigen::Vector3d prev_tail = curve.pointAtFraction(0.0);
  // KeepLength: the arc-length fraction reached by the previous tail (Blender's
  // state->curve_position); it exceeds 1 once the chain overruns the curve end.
  double position = 0.0;
  int segment = 0;
  for (int i = 0; i < bones; ++i) {
    const BonePose& rest = rest_[i];
    BonePose& pose = out[i];
    const Eigen::Matrix3d fk = inherited * rest.rotation;
    pose.head = prev_tail;
    // Blender's tail_blend_fac: the share of the bone still on the curve. A bone overrunning the
    // end turns only that share of the way towards its sphere intersection; one starting past
    // the end follows its parent rigidly.
    double blend = 1.0;
    if (fit) {
      pose.tail = parameters_.empty() ? curve.pointAtFraction(fractions_[i + 1])
                                      : curve.pointAtParameter(parameters_[i + 1]);
    } else if (position < 1.0) {
      segment = curve.leaveSphere(pose.head, lengths_[i], segment, pose.tail);
      const double end = curve.fractionOnSegment(segment, pose.tail);
      if (end >= 1.0) blend = end > position ? (1.0 - position) / (end - position) : 0.0;
      position = end;
    } else {
      blend = 0.0;
      pose.tail = pose.head + lengths_[i] * fk.col(1);
    }
    Eigen::Vector3d dir = pose.tail - pose.head;
    const double len = dir.norm();
    const double sy = len / lengths_[i];
    if (len > 1e-12) {
      dir /= len;
      Eigen::Matrix3d d = shortestArc(fk.col(1), dir);
      if (blend < 1.0) {
        const Eigen::AngleAxisd aa(d);
        d = Eigen::AngleAxisd(aa.angle() * blend, aa.axis()).toRotationMatrix();
      }
      pose.rotation = d * fk;
      inherited = d * inherited;
    } else {
      pose.rotation = fk;
    }
    double sxz = 1.0;
    switch (settings_.xz_scale) {
      case XzScaleMode::None:
      case XzScaleMode::Original: sxz = 1.0; break;  // bones carry no animated scale here
      case XzScaleMode::Inverse: sxz = sy > 0.0 ? 1.0 / sy : 1.0; break;
      case XzScaleMode::VolumePreserving:
        sxz = sy > 0.0 ? std::sqrt(std::pow(1.0 / sy, settings_.bulge)) : 1.0;
        break;
    }
    // Blender blends the constraint's scale with the unscaled pose by the same share.
    pose.scale = Eigen::Vector3d::Ones() + blend * (Eigen::Vector3d(sxz, sy, sxz) - Eigen::Vector3d::Ones());
    if (blend < 1.0) pose.tail = pose.head + pose.scale.y() * lengths_[i] * pose.rotation.col(1);
    prev_tail = pose.tail;
  }
}

void SplineIkChain::bindCurveParameters(const ArcLengthPolyline& rest) {
  parameters_.clear();
  if (!settings_.curve_parameter_joints) return;
  for (double f : fractions_) parameters_.push_back(rest.parameterAtFraction(f));
}

Eigen::Matrix3Xd evenJointsOnCurve(const ArcLengthPolyline& curve, int bone_count) {
  Eigen::Matrix3Xd joints(3, bone_count + 1);
  for (int j = 0; j <= bone_count; ++j)
    joints.col(j) = curve.pointAtFraction(double(j) / bone_count);
  return joints;
}

}  // namespace emalive::core::rig
