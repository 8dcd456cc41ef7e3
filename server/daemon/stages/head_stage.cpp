#include "server/daemon/stages/head_stage.hpp"

#include <stdexcept>

namespace emalive::server {
namespace {

int findSixDofReference(const core::SensorLayout& layout) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (layout.channels[c].dof == 6 && core::isReferenceRole(layout.channels[c].role)) return c;
  return -1;
}

// True when the layout's reference rule has a left/right pair to orient the frame by (with a
// single reference the rule would only take the device's axes).
bool hasLeftRightPair(const core::SensorLayout& l) {
  using R = core::SensorRole;
  return (l.findRole(R::RefLeftEar) >= 0 && l.findRole(R::RefRightEar) >= 0) ||
         (l.findRole(R::RefLeft) >= 0 && l.findRole(R::RefRight) >= 0);
}

}  // namespace

HeadStage::HeadStage(const core::SensorLayout& layout, std::optional<core::HeadFrame> given)
    : layout_(layout), six_dof_channel_(findSixDofReference(layout)) {
  if (given) {
    tracker_.emplace(*given);
  } else if (six_dof_channel_ < 0) {
    // Checked now so that a layout without usable reference coils fails at start; the frame
    // itself comes from the first measured frame (the layout's nominal poses are not the
    // speaker's).
    std::string why;
    if (!core::headFrameFromLayout(layout, &why))
      throw std::runtime_error("head correction needs the layout's reference coils: " + why +
                               " (set pipeline.coordinates to \"autokal\" to stream as measured)");
  }
  device_poses_.resize(static_cast<std::size_t>(layout.channelCount()));
}

std::optional<Eigen::Isometry3d> HeadStage::initialHeadPose(const Eigen::Isometry3d& T_device_ref) {
  if (tracker_) {  // a bite-plate frame: fit it once, then follow the 6-DOF sensor
    core::HeadFit f = tracker_->fit(device_poses_);
    if (!f.ok) return std::nullopt;
    return f.T_autokal_head;
  }
  if (hasLeftRightPair(layout_))
    if (auto T = core::headPoseFromReferences(layout_, device_poses_)) return *T;
  return T_device_ref;  // the reference sensor's own frame
}

std::optional<Eigen::Isometry3d> HeadStage::headPose(const PipelineFrame& f) {
  if (six_dof_channel_ >= 0 && six_dof_channel_ < static_cast<int>(f.poses.size())) {
    const PipelinePose& ref = f.poses[static_cast<std::size_t>(six_dof_channel_)];
    if (ref.hasPose() && ref.has_rotation) {
      Eigen::Isometry3d T_device_ref = Eigen::Isometry3d::Identity();
      T_device_ref.linear() = ref.rotation.toRotationMatrix();
      T_device_ref.translation() = ref.pos_mm;
      if (!T_ref_head_) {
        if (auto T0 = initialHeadPose(T_device_ref)) T_ref_head_ = T_device_ref.inverse() * *T0;
      }
      if (T_ref_head_) return T_device_ref * *T_ref_head_;
    }
  }
  // The reference-coil fit (also the fall-back while a 6-DOF reference is missing).
  if (!tracker_) {
    if (auto measured = core::headFrameFromReferences(layout_, device_poses_)) tracker_.emplace(*measured);
  }
  if (tracker_) {
    core::HeadFit fit = tracker_->fit(device_poses_);
    if (fit.ok) last_fit_ = std::move(fit);
  }
  if (last_fit_) return last_fit_->T_autokal_head;
  return std::nullopt;
}

void HeadStage::process(PipelineFrame& f) {
  for (std::size_t c = 0; c < device_poses_.size(); ++c) {
    const PipelinePose* p = c < f.poses.size() ? &f.poses[c] : nullptr;
    device_poses_[c] = p && p->hasPose() ? core::CoilPose{p->pos_mm, p->axis} : core::CoilPose::missing();
  }
  const std::optional<Eigen::Isometry3d> T = headPose(f);
  f.in_head_frame = T.has_value();
  if (!T) {
    for (PipelinePose& p : f.poses)
      if (p.hasPose()) p.clear(protocol::CoilStatus::Failed);  // solved, but no head frame yet
    return;
  }
  const Eigen::Isometry3d T_head_device = T->inverse();
  const Eigen::Quaterniond q_head_device(T_head_device.linear());
  for (PipelinePose& p : f.poses) {
    if (!p.hasPose()) continue;
    p.pos_mm = T_head_device * p.pos_mm;
    p.axis = (T_head_device.linear() * p.axis).normalized();
    if (p.has_rotation) p.rotation = q_head_device * p.rotation;
  }
}

}  // namespace emalive::server
