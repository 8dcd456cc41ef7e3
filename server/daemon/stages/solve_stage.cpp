#include "server/daemon/stages/solve_stage.hpp"
#include "server/log/log.hpp"

#include <cstdio>
#include <limits>

namespace emalive::server {
namespace {

protocol::CoilStatus toWire(core::SolveStatus s) {
  switch (s) {
    case core::SolveStatus::Converged: return protocol::CoilStatus::Ok;
    // An uncertain pose is usable but needed more than the warm start: "recovered" on the wire.
    case core::SolveStatus::Recovered:
    case core::SolveStatus::Uncertain: return protocol::CoilStatus::Recovered;
    case core::SolveStatus::Failed: return protocol::CoilStatus::Failed;
    case core::SolveStatus::MissingInput: return protocol::CoilStatus::Missing;
  }
  return protocol::CoilStatus::Missing;
}

}  // namespace

SolveStage::SolveStage(const core::SolverOptions& options, core::T6Polarity polarity)
    : solver_(options, polarity, protocol::kAg500Channels),
      summaries_(protocol::kAg500Channels),
      amp_(protocol::kAg500ValuesPerFrame) {}

void SolveStage::process(PipelineFrame& f) {
  const protocol::Frame& in = *f.input;
  f.solver_failures = 0;
  f.solver_inputs = 0;
  if (!in.isAg500Amplitudes()) {
    if (unsolvable_++ == 0)
      logging::logf(logging::Level::Warn,
                    "serve: the source delivers %d x %d amplitudes; the AG500 solver takes 12 x 6 only, "
                    "so these frames are not solved (an AG501 reports its own poses: use them)",
                    int(in.sensors), int(in.transmitters));
    for (PipelinePose& p : f.poses) p.clear();
    return;
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < protocol::kAg500Channels; ++c) {
    if (in.channelValid(c)) ++f.solver_inputs;
    for (int t = 0; t < protocol::kAg500Transmitters; ++t)
      amp_[static_cast<std::size_t>(6 * c + t)] = in.channelValid(c) ? in.at(c, t) : nan;
  }
  solver_.solveFrame(amp_.data(), summaries_.data());
  for (std::size_t c = 0; c < f.poses.size(); ++c) {
    PipelinePose& p = f.poses[c];
    if (c >= summaries_.size()) {
      p.clear();
      continue;
    }
    const core::SolveSummary& s = summaries_[c];
    p.rms = s.rms;
    if (!core::hasPose(s.status)) {
      p.clear(toWire(s.status));
      if (s.status == core::SolveStatus::Failed) ++f.solver_failures;
      continue;
    }
    p.pos_mm = s.pose.p_mm;
    p.axis = s.pose.axis;
    p.rotation.setIdentity();
    p.has_rotation = false;
    p.status = toWire(s.status);
  }
}

}  // namespace emalive::server
