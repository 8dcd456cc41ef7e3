#include "server/daemon/stages/stage_pipeline.hpp"

#include <chrono>
#include <thread>

#include "drivers/clock.hpp"
#include "server/daemon/live_palate_stage.hpp"
#include "server/daemon/rig_stage.hpp"
#include "server/daemon/stages/device_pose_stage.hpp"
#include "server/daemon/stages/head_stage.hpp"
#include "server/daemon/stages/solve_stage.hpp"
#include "server/daemon/stages/targets_stage.hpp"

namespace emalive::server {

StagePipeline::StagePipeline(const core::SensorLayout& layout, const PipelineOptions& o)
    : layout_(layout), debug_delay_us_(o.debug_delay_us) {
  if (o.solve) add(std::make_unique<SolveStage>(o.solver, o.polarity));
  add(std::make_unique<DevicePoseStage>(layout));
  if (o.head_frame) add(std::make_unique<HeadStage>(layout, o.given_head_frame));
  if (o.rig && o.head_frame) {
    auto rig = std::make_unique<RigStage>(layout, o.palate_contour_mm, o.rig_file);
    rig_ = rig.get();
    add(std::move(rig));
  }
  if (o.live_palate && o.head_frame) {
    auto palate = std::make_unique<LivePalateStage>(layout, static_cast<int>(std::lround(o.solver.sample_rate_hz)));
    if (palate->usable()) {
      palate_ = palate.get();
      add(std::move(palate));
    }
  }
  // Last: it scores the poses (and the mesh) the clients get.
  auto targets = std::make_unique<TargetsStage>(layout, rig_ ? &rig_->tongueTriangles() : nullptr);
  targets_ = targets.get();
  add(std::move(targets));
}

StagePipeline::~StagePipeline() = default;

void StagePipeline::add(std::unique_ptr<Stage> stage) {
  stages_.push_back({std::move(stage), std::make_unique<LatencyStats>()});
}

void StagePipeline::process(const protocol::Frame& frame, PipelineFrame& out) {
  if (debug_delay_us_ > 0) std::this_thread::sleep_for(std::chrono::microseconds(debug_delay_us_));
  out.input = &frame;
  out.poses.resize(static_cast<std::size_t>(layout_.channelCount()));
  for (PipelinePose& p : out.poses) p.clear();
  out.in_head_frame = false;
  out.solver_failures = 0;
  out.solver_inputs = 0;
  out.mesh.reset();
  out.palate_message.clear();
  out.targets_message.clear();
  out.target_events.clear();
  out.target_set_message.clear();
  for (TimedStage& s : stages_) {
    if (!s.stage->runsOn(frame)) continue;
    const std::int64_t t0 = drivers::steadyNowNs();
    s.stage->process(out);
    s.latency->record(double(drivers::steadyNowNs() - t0) * 1e-9);
  }
}

const std::string& StagePipeline::meshTopology() const {
  return rig_ ? rig_->topologyJson() : FrameProcessor::meshTopology();
}

std::optional<protocol::RigInfo> StagePipeline::rigInfo() const {
  if (!rig_) return std::nullopt;
  return rig_->info();
}

bool StagePipeline::requestBindPose(int samples) {
  if (!rig_) return false;
  rig_->requestBindPose(samples);
  return true;
}

std::vector<StageLatency> StagePipeline::stageLatencies() const {
  std::vector<StageLatency> out;
  for (const TimedStage& s : stages_) out.push_back({s.stage->name(), s.latency.get()});
  return out;
}

std::vector<std::string> StagePipeline::stageNames() const {
  std::vector<std::string> out;
  for (const TimedStage& s : stages_) out.push_back(s.stage->name());
  return out;
}

}  // namespace emalive::server
