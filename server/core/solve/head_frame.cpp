#include "server/core/solve/head_frame.hpp"

namespace emalive::core {

namespace {

const CoilPose* pick(const SensorLayout& layout, const std::vector<CoilPose>& poses, SensorRole role) {
  const int c = layout.findRole(role);
  if (c < 0 || c >= static_cast<int>(poses.size()) || !poses[c].valid()) return nullptr;
  return &poses[c];
}

bool fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

}  // namespace

std::vector<CoilPose> restPoses(const SensorLayout& layout) {
  std::vector<CoilPose> p;
  for (const auto& s : layout.channels) p.push_back({s.rest_pos_mm, s.rest_axis});
  return p;
}

std::optional<Eigen::Isometry3d> headPoseFromReferences(const SensorLayout& layout,
                                                        const std::vector<CoilPose>& poses,
                                                        int origin_channel, std::string* why) {
  const CoilPose* le = pick(layout, poses, SensorRole::RefLeftEar);
  const CoilPose* re = pick(layout, poses, SensorRole::RefRightEar);
  if (!(le && re)) {
    le = pick(layout, poses, SensorRole::RefLeft);
    re = pick(layout, poses, SensorRole::RefRight);
  }
  const CoilPose* nose = pick(layout, poses, SensorRole::RefNoseBridge);
  const CoilPose* inc = pick(layout, poses, SensorRole::RefUpperIncisor);
  std::vector<Eigen::Vector3d> refs;
  for (int c : layout.referenceChannels())
    if (c < static_cast<int>(poses.size()) && poses[c].valid()) refs.push_back(poses[c].pos_mm);
  if (refs.empty()) {
    fail(why, "the layout names no reference coil with a valid pose");
    return std::nullopt;
  }

  Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  if (le && re) y = le->pos_mm - re->pos_mm;
  if (!(y.norm() > 1e-6)) {
    fail(why, "the left and right reference coils coincide");
    return std::nullopt;
  }
  y.normalize();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  if (le && re && (nose || inc)) {
    Eigen::Vector3d front = Eigen::Vector3d::Zero();
    int n = 0;
    if (nose) front += nose->pos_mm, ++n;
    if (inc) front += inc->pos_mm, ++n;
    x = front / n - 0.5 * (le->pos_mm + re->pos_mm);
  }
  x -= x.dot(y) * y;
  if (!(x.norm() > 1e-6)) {
    fail(why, "the forward direction is parallel to the left-right axis");
    return std::nullopt;
  }
  x.normalize();
  const Eigen::Vector3d z = x.cross(y);

  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (origin_channel >= 0) {
    if (origin_channel >= static_cast<int>(poses.size()) || !poses[origin_channel].valid()) {
      fail(why, "the origin channel " + std::to_string(origin_channel + 1) + " has no valid pose");
      return std::nullopt;
    }
    origin = poses[origin_channel].pos_mm;
  } else if (inc) {
    origin = inc->pos_mm;
  } else if (le && re) {
    origin = 0.5 * (le->pos_mm + re->pos_mm);
  } else {
    for (const auto& r : refs) origin += r;
    origin /= static_cast<double>(refs.size());
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = origin;
  return T;
}

std::optional<HeadFrame> headFrameFromReferences(const SensorLayout& layout,
                                                 const std::vector<CoilPose>& poses,
                                                 int origin_channel, std::string* why) {
  auto T = headPoseFromReferences(layout, poses, origin_channel, why);
  if (!T) return std::nullopt;
  HeadFrame f;
  f.definition = "reference_rule";
  if (origin_channel >= 0)
    f.origin = layout.channels[origin_channel].name;
  else if (layout.findRole(SensorRole::RefUpperIncisor) >= 0)
    f.origin = "ref_upper_incisor";
  else
    f.origin = "reference_midpoint";
  const Eigen::Isometry3d Tinv = T->inverse();
  for (int c : layout.referenceChannels()) {
    if (c >= static_cast<int>(poses.size()) || !poses[c].valid()) continue;
    HeadReferenceCoil r;
    r.channel = c;
    r.name = layout.channels[c].name;
    r.role = layout.channels[c].role;
    r.pos_mm = Tinv * poses[c].pos_mm;
    r.axis = (Tinv.linear() * poses[c].axis).normalized();
    f.references.push_back(r);
  }
  return f;
}

std::optional<HeadFrame> headFrameFromLayout(const SensorLayout& layout, std::string* why) {
  return headFrameFromReferences(layout, restPoses(layout), -1, why);
}

}  // namespace emalive::core
