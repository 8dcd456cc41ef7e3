#pragma once
// Stage "targets": scores the session's biofeedback target set every frame (core/targets,
// docs/biofeedback.md) and writes the `targets` message, the `target_event` messages and, when
// the set changed, the `target_set` message into the frame. Runs last, on the poses in the
// streamed coordinates (and the rig's mesh, for contour targets).
//
// Threads: process() runs on the processing thread; setTargets() and control() come from
// commands (the hub's network thread) and from the daemon at start. One mutex guards the scorer:
// uncontended per frame, held by a command only for its own short work.
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/core/sim/sensor_layout.hpp"
#include "server/core/targets/target_scorer.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

enum class TargetControl { Start, Pause, Resume, Stop };

class TargetsStage : public Stage {
 public:
  // tongue_triangles: the rig's tongue topology (for contour targets); null without a rig.
  TargetsStage(const core::SensorLayout& layout, const Eigen::Matrix3Xi* tongue_triangles);

  const char* name() const override { return "targets"; }
  void process(PipelineFrame& frame) override;

  // Replaces the target set (nullopt: none). Throws core::TargetSetError naming the field when
  // a target's sensor is no sensor name or role of the layout, or a contour target has no rig.
  // Path targets from a recording must have their trajectory filled (loadTrajectories).
  // Returns the new `target_set` message, for the caller to send at once (the daemon hands it
  // to the hub and the log).
  std::string setTargets(std::optional<core::TargetSet> set);
  // Reads each recorded path's .pos file (the layout's channel of its sensor, in the file's own
  // coordinates: give a head-corrected file when serve streams head coordinates). Throws
  // protocol::FormatError for a bad file, core::TargetSetError for an unknown sensor or a file
  // without a usable sample. `base` resolves relative file names.
  void loadTrajectories(core::TargetSet& set, const std::string& base) const;
  // Start, pause, resume or stop the sequence; false with `why` when it does not apply.
  bool control(TargetControl what, std::string& why);
  // {"active": bool, "targets": N, "state": "...", "trial": k, "trials": n} for the status.
  std::string summaryJson() const;
  // The `target_set` message of the current set ("" when none). With each sequence_end event
  // the stage also puts it in the frame (the state changed to done).
  std::string setMessage() const;

 private:
  int resolve(const std::string& sensor) const;  // layout channel, -1 if none
  std::string setMessageLocked() const;

  core::SensorLayout layout_;
  const Eigen::Matrix3Xi* tongue_triangles_;
  mutable std::mutex mutex_;
  std::optional<core::TargetScorer> scorer_;
  std::vector<int> channel_;       // per target: the layout channel (-1 for contour targets)
  bool any_contour_ = false;
  // Per-frame scratch (processing thread).
  std::vector<Eigen::Vector3d> sensor_mm_;
  std::vector<Eigen::Vector4d> section_;
  std::vector<core::TargetReading> readings_;
  std::vector<core::TargetEvent> events_;
};

}  // namespace emalive::server
