#include "server/daemon/solver_processor.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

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

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

}  // namespace

protocol::PosRecord toPosRecord(const protocol::CoilPose& c) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const bool pose = c.status == protocol::CoilStatus::Ok || c.status == protocol::CoilStatus::Recovered;
  if (!pose) return {nan, nan, nan, nan, nan, c.rms, 0.0f};
  const double ux = c.axis[0], uy = c.axis[1], uz = c.axis[2];
  const double phi = std::atan2(uy, ux) * kRadToDeg;
  const double theta = std::asin(std::max(-1.0, std::min(1.0, uz))) * kRadToDeg;
  return {c.pos_mm[0], c.pos_mm[1], c.pos_mm[2], float(phi), float(theta), c.rms, 0.0f};
}

SolverProcessor::SolverProcessor(const core::SensorLayout& layout, const SolverProcessorOptions& o)
    : solver_(o.solver, o.polarity, layout.channelCount()), layout_(layout), head_correction_(o.head_frame) {
  if (o.head_frame && o.given_head_frame) {
    head_.emplace(*o.given_head_frame);
  } else if (o.head_frame) {
    // Checked now so a layout without usable reference coils fails at start; the frame itself
    // comes from the first measured frame (the layout's nominal poses are not the speaker's).
    std::string why;
    if (!core::headFrameFromLayout(layout, &why))
      throw std::runtime_error("head correction needs the layout's reference coils: " + why +
                               " (set pipeline.coordinates to \"autokal\" to stream as solved)");
  }
  if (o.rig && o.head_frame) {
    std::vector<std::string> names;
    for (const auto& ch : layout.channels) names.push_back(ch.name);
    rig_ = std::make_unique<RigStage>(names, o.palate_contour_mm, o.rig_file);
  }
  if (o.live_palate && o.head_frame) {
    auto palate = std::make_unique<LivePalateStage>(layout, static_cast<int>(std::lround(o.solver.sample_rate_hz)));
    if (palate->usable()) palate_ = std::move(palate);
  }
  summaries_.resize(static_cast<std::size_t>(solver_.channels()));
  poses_.resize(summaries_.size());
  amp_.resize(summaries_.size() * 6);
  debug_delay_us_ = o.debug_delay_us;
}

void SolverProcessor::process(const protocol::AmpFrame& frame, ProcessedFrame& out) {
  if (debug_delay_us_ > 0) std::this_thread::sleep_for(std::chrono::microseconds(debug_delay_us_));
  const int n = solver_.channels();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < n; ++c)
    for (int t = 0; t < 6; ++t)
      amp_[6 * c + t] = (c < protocol::kAg500Channels && frame.channelValid(c)) ? frame.at(c, t) : nan;
  solver_.solveFrame(amp_.data(), summaries_.data());

  for (int c = 0; c < n; ++c) {
    const auto& s = summaries_[c];
    poses_[c] = core::hasPose(s.status) ? core::CoilPose{s.pose.p_mm, s.pose.axis} : core::CoilPose::missing();
  }
  bool frame_ok = true;
  const core::HeadFit* fit = nullptr;
  if (head_correction_ && !head_) {
    if (auto measured = core::headFrameFromReferences(layout_, poses_)) head_.emplace(*measured);
  }
  if (head_correction_) frame_ok = false;
  if (head_) {
    core::HeadFit f = head_->fit(poses_);
    if (f.ok) last_fit_ = std::move(f);
    fit = last_fit_ ? &*last_fit_ : nullptr;
    frame_ok = fit != nullptr;
  }
  out.coils.resize(static_cast<std::size_t>(n));
  out.records.resize(static_cast<std::size_t>(n));
  out.solver_failures = 0;
  for (int c = 0; c < n; ++c) {
    const auto& s = summaries_[c];
    protocol::CoilPose& w = out.coils[c];
    w.status = toWire(s.status);
    w.rms = static_cast<float>(s.rms);
    if (s.status == core::SolveStatus::Failed) ++out.solver_failures;
    core::CoilPose p = poses_[c];
    if (core::hasPose(s.status) && !frame_ok) {  // solved, but no head frame to express it in yet
      w.status = protocol::CoilStatus::Failed;
      p = core::CoilPose::missing();
    }
    if (fit && core::hasPose(s.status)) p = core::HeadTracker::toHead(*fit, p);
    for (int k = 0; k < 3; ++k) {
      w.pos_mm[k] = static_cast<float>(p.pos_mm[k]);
      w.axis[k] = static_cast<float>(p.axis[k]);
    }
    out.records[c] = toPosRecord(w);
  }
  if (rig_) out.mesh = std::make_shared<protocol::MeshFrame>(rig_->evaluate(out.coils));
  out.palate_message.clear();
  if (palate_ && frame_ok) out.palate_message = palate_->add(out.coils);
}

const std::string& SolverProcessor::meshTopology() const {
  return rig_ ? rig_->topologyJson() : FrameProcessor::meshTopology();
}

std::optional<protocol::RigInfo> SolverProcessor::rigInfo() const {
  if (!rig_) return std::nullopt;
  return rig_->info();
}

bool SolverProcessor::requestBindPose(int samples) {
  if (!rig_) return false;
  rig_->requestBindPose(samples);
  return true;
}

}  // namespace emalive::server
