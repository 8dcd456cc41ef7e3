#pragma once
// The template tongue (docs/biofeedback.md): a recorded production — a clinician's model — played
// as a ghost beside the live tongue, in step with the live device clock from a start command,
// looping. The recording (a position file in any format `emalive info` reads, or an AG500 .amp,
// solved as it plays) goes through a pipeline of its own (solve for amplitudes, head correction,
// the rig), so the ghost is in the same head frame and drawn by the same rig as the live tongue.
//
// Processing thread only, except the constructor (the command that loads it).
#include <memory>
#include <string>
#include <vector>

#include "protocol/frame.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/stages/stage_pipeline.hpp"

namespace emalive::server {

class TemplatePlayer {
 public:
  // Loads every sample of `file` (at most 10 minutes at its rate). `pipeline` gives the live
  // pipeline's solver, head-frame and rig settings (live palate and targets are left out).
  // Throws protocol::FormatError for a bad file, std::runtime_error when the file has other
  // channels than the layout, or the pipeline cannot be built for it.
  TemplatePlayer(const std::string& file, const core::SensorLayout& layout, PipelineOptions pipeline, bool loop);

  // The template's frame at `t_s` seconds of live device time since the start (held at the end
  // when not looping). Evaluates only when the template sample changes; false when it did not
  // (out is then unchanged).
  bool step(double t_s, PipelineFrame& out);

  double durationS() const { return double(frames_.size()) / rate_hz_; }
  double rateHz() const { return rate_hz_; }
  std::size_t samples() const { return frames_.size(); }
  const std::string& file() const { return file_; }
  int loops() const { return loops_; }  // how many times it has played through
  bool looping() const { return loop_; }
  // The sample shown last (0-based; 0 before the first step).
  std::size_t sample() const { return last_ == kNone ? 0 : last_; }

 private:
  std::string file_;
  double rate_hz_ = 200;
  bool loop_ = true;
  std::vector<protocol::Frame> frames_;
  std::unique_ptr<StagePipeline> pipeline_;
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t last_ = kNone;
  int loops_ = 0;
};

}  // namespace emalive::server
