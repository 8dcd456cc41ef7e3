#pragma once
// Stage "poses": the poses a device solved itself (Carstens' real-time positions, the NDI Wave's
// tools, a replayed .pos) into the pipeline's poses, in the device's frame. Runs on pose frames
// only (amplitude frames go through "solve").
//   position: the record's x, y, z (mm);
//   axis: from the full rotation when the device reports one (R e_k, k = the layout channel's
//     coil_axis, default local z), else from the record's phi/theta;
//   rotation: kept (the head stage can use a 6-DOF reference's as the head frame);
//   rms: the device's figure; status ok when the device marked the sensor valid and the
//     position and axis are finite, else missing.
#include <vector>

#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

class DevicePoseStage : public Stage {
 public:
  explicit DevicePoseStage(const core::SensorLayout& layout);
  const char* name() const override { return "poses"; }
  bool runsOn(const protocol::Frame& f) const override { return f.kind == protocol::FrameKind::Poses; }
  void process(PipelineFrame& frame) override;

 private:
  std::vector<int> coil_axis_;  // per layout channel
};

}  // namespace emalive::server
