#pragma once
// What flows through the processing stages (docs/pipeline.md): one internal pose per sensor of
// the layout, in double precision, with its full rotation when the device reports one, and what
// the later stages add (mesh, palate message). Converted to the wire's floats only when encoding
// (wire_poses.hpp).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "protocol/frame.hpp"
#include "protocol/messages/frame_messages.hpp"
#include "protocol/messages/mesh_encoder.hpp"

namespace emalive::server {

struct PipelinePose {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d pos_mm = Eigen::Vector3d::Constant(kNaN);
  Eigen::Vector3d axis = Eigen::Vector3d::Constant(kNaN);  // unit coil axis
  // Sensor frame -> the current frame (device, then head), when the device reports the full
  // rotation (NDI Wave quaternions); identity and false otherwise.
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  bool has_rotation = false;
  double rms = 0.0;  // solver rms (TAPADM units) or the device's own error figure
  protocol::CoilStatus status = protocol::CoilStatus::Missing;

  bool hasPose() const { return protocol::hasPose(status); }
  // No pose (status Missing or Failed): position and axis NaN.
  void clear(protocol::CoilStatus why = protocol::CoilStatus::Missing) {
    pos_mm.setConstant(kNaN);
    axis.setConstant(kNaN);
    rotation.setIdentity();
    has_rotation = false;
    status = why;
  }
};

struct PipelineFrame {
  const protocol::Frame* input = nullptr;  // the device frame being processed
  std::vector<PipelinePose> poses;         // one per layout channel
  // True once the head stage has expressed the poses in the head frame (false without head
  // correction, or before a head frame is known).
  bool in_head_frame = false;
  int solver_inputs = 0;                   // channels the solve stage had valid input for
  int solver_failures = 0;                 // channels with valid input but no pose
  std::shared_ptr<protocol::MeshFrame> mesh;  // null without a rig
  std::string palate_message;              // a new live palate estimate (about 1 Hz), else empty
  // Stage "targets" (docs/biofeedback.md): this frame's `targets` message (empty without a target
  // set), the `target_event` messages it caused, and a new `target_set` message when the set or
  // its sequence state changed.
  std::string targets_message;
  std::vector<std::string> target_events;
  std::string target_set_message;
};

// One step of processing. The processing thread is the only caller: no locking needed.
class Stage {
 public:
  virtual ~Stage() = default;
  // The stage's name in /metrics (emalive_stage_latency_seconds{stage="…"}) and the status.
  virtual const char* name() const = 0;
  // Whether the stage applies to this device frame (solve: amplitude frames only).
  virtual bool runsOn(const protocol::Frame&) const { return true; }
  virtual void process(PipelineFrame& frame) = 0;
};

}  // namespace emalive::server
