#pragma once
// Solves all channels of an AG500 frame (12 sensors x 6 transmitters): one ChannelTracker per
// channel sharing one global-search grid. Single-threaded; callers that want threads give each
// thread its own set of channels through solveChannel() (channels are independent, so the result
// is the same for any split).
#include <array>
#include <memory>
#include <vector>

#include "protocol/ag500_constants.hpp"
#include "server/core/solve/channel_tracker.hpp"

namespace emalive::core {

using protocol::kAg500Channels;

class FrameSolver {
 public:
  // cf[c]: channel c's per-transmitter model factors (calibration factor x polarity sign).
  FrameSolver(const SolverOptions& options, T6Polarity polarity, const std::vector<Vec6>& cf);
  // All-ones calibration for `channels` channels.
  FrameSolver(const SolverOptions& options, T6Polarity polarity, int channels = kAg500Channels);

  int channels() const { return static_cast<int>(trackers_.size()); }
  // amplitudes: channels() x 6 values, channel-major (the .amp sample layout).
  void solveFrame(const float* amplitudes, SolveSummary* out);
  // One channel's next sample; channel c's samples must arrive in order.
  SolveSummary solveChannel(int channel, const Vec6& amplitudes) { return trackers_[channel].solve(amplitudes); }
  ChannelTracker& tracker(int channel) { return trackers_[channel]; }
  const Ag500Model& model() const { return model_; }

 private:
  Ag500Model model_;
  std::unique_ptr<GlobalSearch> search_;
  std::vector<ChannelTracker> trackers_;
};

}  // namespace emalive::core
