#pragma once
// The daemon's processing chain: the per-channel pose solver (core::FrameSolver), then, with
// coordinates "head", head correction (core::HeadTracker with the layout's reference rule) so
// that poses are in the head frame. When a sample's head fit fails the last good head pose is
// used; before any good fit the poses are reported as failed rather than in the wrong frame.
// With a rig (head frame only) each frame also poses the demo rig for the mesh stream.
#include <memory>
#include <optional>

#include <Eigen/Geometry>

#include "server/core/sim/sensor_layout.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "server/core/solve/head_tracker.hpp"
#include "server/daemon/frame_processor.hpp"
#include "server/daemon/live_palate_stage.hpp"
#include "server/daemon/rig_stage.hpp"

namespace emalive::server {

struct SolverProcessorOptions {
  core::SolverOptions solver;
  core::T6Polarity polarity = core::T6Polarity::New;
  bool head_frame = true;
  // The head frame to use (from a bite-plate HEADFRAME.json); without one it is taken from the
  // first frame in which every reference coil of the layout is solved.
  std::optional<core::HeadFrame> given_head_frame;
  // The session's palate contour (head frame, from `emalive palate`) for the rig's topology.
  std::vector<Eigen::Vector3d> palate_contour_mm;
  bool rig = true;  // a rig (needs head_frame and the coils its hooks name)
  std::string rig_file = "demo";  // "demo" (the built-in default rig) or a rig file
  bool live_palate = true;  // estimate the palate from the tongue coils (head_frame only)
  int debug_delay_us = 0;  // testing only: sleep this long in each process() (pipeline.debug_processing_delay_us)
};

class SolverProcessor : public FrameProcessor {
 public:
  // Throws std::runtime_error when head correction is asked for and the layout has no usable
  // reference coils.
  SolverProcessor(const core::SensorLayout& layout, const SolverProcessorOptions& options);

  void process(const protocol::AmpFrame& frame, ProcessedFrame& out) override;
  int channels() const override { return solver_.channels(); }
  const std::string& meshTopology() const override;
  std::optional<protocol::RigInfo> rigInfo() const override;
  bool livePalate() const override { return palate_ != nullptr; }
  bool requestBindPose(int samples) override;

 private:
  core::FrameSolver solver_;
  core::SensorLayout layout_;
  bool head_correction_ = false;
  std::optional<core::HeadTracker> head_;
  std::optional<core::HeadFit> last_fit_;
  std::vector<core::SolveSummary> summaries_;
  std::vector<core::CoilPose> poses_;
  std::vector<float> amp_;
  std::unique_ptr<RigStage> rig_;
  std::unique_ptr<LivePalateStage> palate_;  // head frame only, layouts with tongue coils
  int debug_delay_us_ = 0;
};

// A PosRecord from a pose (phi/theta from the axis, degrees).
protocol::PosRecord toPosRecord(const protocol::CoilPose& pose);

}  // namespace emalive::server
