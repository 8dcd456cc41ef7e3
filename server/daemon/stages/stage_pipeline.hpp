#pragma once
// The daemon's processing as a list of stages built once from the configuration (after
// libsurvive's hook lists), each timed into its own latency histogram
// (emalive_stage_latency_seconds{stage="…"} on /metrics, `latency.stages` in the status):
//   solve   AG500 amplitude frames -> poses (Autokal)            amplitude frames only
//   poses   the device's own poses -> poses (device frame)        pose frames only
//   head    -> head frame (reference coils or a 6-DOF reference)  coordinates "head"
//   rig     tongue and jaw mesh from the head-frame coils         with a rig
//   palate  live palate estimate from the tongue coils            head frame, tongue coils
//   targets biofeedback target scores and events                  always (idle without a set)
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/core/model/ag500_geometry.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/solve/head_frame.hpp"
#include "server/core/solve/solver_options.hpp"
#include "server/daemon/frame_processor.hpp"

namespace emalive::server {

class RigStage;
class LivePalateStage;
class TargetsStage;

struct PipelineOptions {
  core::SolverOptions solver;
  core::T6Polarity polarity = core::T6Polarity::New;
  bool solve = true;  // include the solve stage (false for sources known to deliver poses only)
  bool head_frame = true;
  // The head frame to use (from a bite-plate HEADFRAME.json); without one it is taken from the
  // first frame in which the reference coils are measured.
  std::optional<core::HeadFrame> given_head_frame;
  // The session's palate contour (head frame, from `emalive palate`) for the rig's topology.
  std::vector<Eigen::Vector3d> palate_contour_mm;
  bool rig = true;                // a rig (needs head_frame and the coils its hooks name)
  std::string rig_file = "demo";  // "demo" (the built-in default rig) or a rig file
  bool live_palate = true;        // estimate the palate from the tongue coils (head_frame only)
  int debug_delay_us = 0;         // testing only: sleep this long per frame (pipeline.debug_processing_delay_us)
};

class StagePipeline : public FrameProcessor {
 public:
  // Throws std::runtime_error when head correction is asked for and the layout has no usable
  // reference coils, or the rig needs a coil the layout lacks (and protocol::FormatError for a
  // bad rig file).
  StagePipeline(const core::SensorLayout& layout, const PipelineOptions& options);
  ~StagePipeline() override;

  void process(const protocol::Frame& frame, PipelineFrame& out) override;
  int channels() const override { return layout_.channelCount(); }
  const std::string& meshTopology() const override;
  std::optional<protocol::RigInfo> rigInfo() const override;
  bool livePalate() const override { return palate_ != nullptr; }
  bool requestBindPose(int samples) override;
  std::vector<StageLatency> stageLatencies() const override;
  // The stage names in processing order.
  std::vector<std::string> stageNames() const;
  RigStage* rig() { return rig_; }
  TargetsStage* targets() override { return targets_; }

 private:
  struct TimedStage {
    std::unique_ptr<Stage> stage;
    std::unique_ptr<LatencyStats> latency;
  };
  void add(std::unique_ptr<Stage> stage);

  core::SensorLayout layout_;
  std::vector<TimedStage> stages_;
  RigStage* rig_ = nullptr;              // in stages_, when there is a rig
  LivePalateStage* palate_ = nullptr;    // in stages_
  TargetsStage* targets_ = nullptr;      // in stages_ (always there)
  int debug_delay_us_ = 0;
};

}  // namespace emalive::server
