#pragma once
// The rig side of `emalive animate` (docs/animate.md): loads a rig file (default
// config/rigs/mngu0.json of the source tree, else the built-in demo rig that `serve` uses),
// binds it to a session (per-coordinate median of N samples from a start sample), fits the jaw
// hinge from the session's whole jaw path when the rig asks for a fitted hinge, and poses it
// for the chosen output frames. Coils without a pose hold their last position (the bind
// position before the first one), so every frame can be evaluated on its own, in any order.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "server/cli/animate_session.hpp"
#include "server/core/rig/rig.hpp"

namespace emalive::cli {

struct AnimateRigOptions {
  double rate_hz = 50;            // output frames per second; 0: every sample
  int bind_samples = 20;          // median of this many samples ...
  std::uint64_t bind_from = 0;    // ... starting at this sample
  bool fit_hinge = true;          // fit the jaw hinge from the session when the rig says "fitted"
};

class AnimateRig {
 public:
  // rig_path empty: the default rig. Throws FormatError for a bad rig file.
  explicit AnimateRig(const std::string& rig_path);
  ~AnimateRig();

  const std::vector<std::string>& sensors() const;
  const std::string& rigName() const { return name_; }

  // Binds, fits the jaw and picks the frames: every k-th sample, k = round(rate / rate_hz).
  // Throws UsageError for options outside the session, DataError when a bound coil has no
  // finite position in the bind samples.
  void prepare(SessionCoils coils, const AnimateRigOptions& options);

  std::size_t frameCount() const { return frame_samples_.size(); }
  std::uint64_t frameSample(std::size_t f) const { return frame_samples_[f]; }
  double frameTime(std::size_t f) const { return static_cast<double>(frame_samples_[f]) / coils_.rate_hz; }
  double frameRateHz() const { return coils_.rate_hz / static_cast<double>(step_); }
  const SessionCoils& coils() const { return coils_; }
  // Poses the rig for frame f; the reference stays valid until the next call.
  const core::rig::RigFrame& evaluate(std::size_t f);

  const core::rig::TriMesh& tongueRest() const;
  // The rig posed at its bind pose (after prepare): the rest mesh moved only by the collision
  // pass when the rest tongue touches the palate/teeth. Frames equal to the bind pose give it.
  const core::rig::TriMesh& tongueAtBind() const { return tongue_at_bind_; }
  const core::rig::TriMesh& maxilla() const;   // empty when the rig has none
  const core::rig::TriMesh& mandible() const;  // empty when the rig has none
  const std::string& jawNote() const { return jaw_note_; }  // the hinge fit, for the summary

 private:
  struct Loaded;
  std::unique_ptr<Loaded> loaded_;
  std::string name_;
  SessionCoils coils_;
  std::vector<std::uint64_t> frame_samples_;
  std::uint64_t step_ = 1;
  std::string jaw_note_;
  core::rig::TriMesh tongue_at_bind_;
};

}  // namespace emalive::cli
