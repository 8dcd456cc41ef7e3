#pragma once
// Stage "solve": AG500 amplitude frames (12 x 6) -> poses, by the TAPADM-class solver
// (core::FrameSolver), in the Autokal frame. Runs on amplitude frames only. Amplitudes of
// another shape (an AG501's N x 9) are never fed to the solver: it models the AG500's
// transmitters only. Such frames come out with every sensor missing, are counted, and the
// first one is reported on stderr.
#include <cstdint>
#include <vector>

#include "server/core/solve/frame_solver.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

class SolveStage : public Stage {
 public:
  SolveStage(const core::SolverOptions& options, core::T6Polarity polarity);
  const char* name() const override { return "solve"; }
  bool runsOn(const protocol::Frame& f) const override { return f.kind == protocol::FrameKind::Amplitudes; }
  void process(PipelineFrame& frame) override;
  // Amplitude frames of a shape the AG500 solver does not take.
  std::uint64_t unsolvableFrames() const { return unsolvable_; }

 private:
  core::FrameSolver solver_;
  std::vector<core::SolveSummary> summaries_;
  std::vector<float> amp_;
  std::uint64_t unsolvable_ = 0;
};

}  // namespace emalive::server
