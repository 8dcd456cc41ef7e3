#pragma once
// Replay of a recorded sweep as a live source — the simulated device — paced at the file's rate
// times the speed factor (0 = as fast as possible), with loop, pause and seek. It re-emits
// exactly the values stored in the file:
//   .amp (AG500 12 x 6, AG50x N x 9): amplitude frames, N x T as in the file;
//   .pos (AG500, AG50x): pose frames, the seven Carstens values per sensor as in the file.
// A frame log beside the sweep (NNNN.frames, written by the recorder: docs/formats.md) restores
// what the sweep cannot hold: sequence numbers, device timestamps and counters, full rotations.
// Without one, seq = sample index and t_device_s = seq / rate. Looping adds the sweep's span to
// seq and its duration to t_device_s at every pass, so a recording of a replay holds the same
// values as the file and sequence numbers keep increasing.
#include <memory>
#include <optional>

#include "drivers/paced_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/formats/frame_log.hpp"
#include "protocol/formats/sweep_random_reader.hpp"

namespace emalive::drivers {

class ReplaySource : public PacedSource {
 public:
  // Opens the file and its frame log if there is one (throws protocol::FormatError, also for a
  // file with more than 24 sensors or a log that does not match the sweep). Rate:
  // options.rate_hz, else the AG50x header, else 200 Hz (AG500).
  explicit ReplaySource(const ReplayOptions& options, std::shared_ptr<Clock> clock = nullptr);
  ~ReplaySource() override;

  PlaybackControl* playback() override { return this; }
  std::optional<double> durationS() const override { return static_cast<double>(samples_) / rateHz(); }
  std::optional<protocol::FrameKind> frameKind() const override { return kind_; }
  std::uint64_t samples() const { return samples_; }
  const protocol::SweepHeader& header() const { return file_->header(); }
  bool hasFrameLog() const { return log_ != nullptr; }

 protected:
  bool produce(protocol::Frame& frame) override;
  void doSeek(double seconds) override;

 private:
  ReplaySource(const ReplayOptions& options, std::unique_ptr<protocol::SweepRandomReader> file,
               std::shared_ptr<Clock> clock);
  static double chooseRate(const ReplayOptions& options, const protocol::SweepHeader& header);
  void fillFromSample(protocol::Frame& frame);

  ReplayOptions options_;
  std::unique_ptr<protocol::SweepRandomReader> file_;
  std::unique_ptr<protocol::FrameLogReader> log_;
  protocol::FrameKind kind_;
  std::uint64_t samples_;
  std::uint64_t seq_span_ = 0;  // added to seq at every loop
  std::uint64_t index_ = 0;
  std::uint64_t loops_ = 0;
  std::vector<float> values_;
};

}  // namespace emalive::drivers
