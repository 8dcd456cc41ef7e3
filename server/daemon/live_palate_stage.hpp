#pragma once
// The live palate estimate of the daemon: every frame's solved tongue coils (head frame) go into
// a core::rig::LivePalateEstimator, and about once a second, when the estimate has changed, a
// `palate` message (docs/protocol.md) is made for the hub to stream. Processing thread only.
#include <string>
#include <vector>

#include "server/core/rig/live_palate.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

class LivePalateStage : public Stage {
 public:
  // interval_frames: frames between two looks at the estimate (the source rate: 1 s).
  LivePalateStage(const core::SensorLayout& layout, int interval_frames);

  // True when the layout has tongue coils to estimate from.
  bool usable() const { return !tongue_channels_.empty(); }
  const char* name() const override { return "palate"; }
  // Stage "palate": add() on head-frame poses; frame.palate_message when one is due.
  void process(PipelineFrame& frame) override;
  // Adds this frame's tongue coils (only those with a pose: status ok or recovered) and returns
  // the palate message when one is due, else an empty string.
  std::string add(const std::vector<PipelinePose>& coils_head);

 private:
  std::vector<int> tongue_channels_;
  core::rig::LivePalateEstimator estimator_;
  core::rig::LivePalateSnapshot snapshot_;
  int interval_frames_;
  int frames_since_ = 0;
  std::uint64_t sent_version_ = 0;
};

}  // namespace emalive::server
