#pragma once
// Stage "head": expresses every pose in the head frame (docs/head-frame.md), so that a coil glued
// to the skull keeps its coordinates however the head moves in the field.
//
// Per frame the head's pose T_device_head comes from
//   1. a 6-DOF reference sensor (layout "dof": 6 with a reference role, e.g. the NDI Wave's)
//      whose full rotation the device reports: T_device_head = T_device_ref * T_ref_head, where
//      T_ref_head is fixed when the head frame is set (so one sensor suffices);
//   2. otherwise the rigid fit of the reference coils (core::HeadTracker: weighted Kabsch over
//      points and axes, drifting coils flagged); when a frame's fit fails the last good one is used.
// The head frame itself is a given bite-plate HEADFRAME.json, else the reference rule applied to
// the first frame in which the reference coils are measured; with only a 6-DOF reference and no
// left/right pair, it is that sensor's own frame at that instant.
// Before any head frame is known, solved poses are reported failed rather than in the wrong frame.
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "server/core/sim/sensor_layout.hpp"
#include "server/core/solve/head_frame.hpp"
#include "server/core/solve/head_tracker.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

class HeadStage : public Stage {
 public:
  // Throws std::runtime_error when the layout has neither usable reference coils nor a 6-DOF
  // reference.
  HeadStage(const core::SensorLayout& layout, std::optional<core::HeadFrame> given);
  const char* name() const override { return "head"; }
  void process(PipelineFrame& frame) override;

  // The 0-based channel of the 6-DOF reference, or -1.
  int sixDofReference() const { return six_dof_channel_; }

 private:
  std::optional<Eigen::Isometry3d> headPose(const PipelineFrame& f);
  std::optional<Eigen::Isometry3d> initialHeadPose(const Eigen::Isometry3d& T_device_ref);

  core::SensorLayout layout_;
  std::optional<core::HeadTracker> tracker_;  // reference-coil fit
  int six_dof_channel_ = -1;
  std::optional<Eigen::Isometry3d> T_ref_head_;  // 6-DOF path, once the head frame is set
  std::optional<core::HeadFit> last_fit_;
  std::vector<core::CoilPose> device_poses_;  // scratch
};

}  // namespace emalive::server
