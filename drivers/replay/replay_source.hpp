#pragma once
// Replay of an AG500 or AG50x .amp sweep as a live source, paced at the file's rate times the
// speed factor (0 = as fast as possible), with loop, pause and seek. It re-emits exactly the
// values stored in the file. Frame numbering: seq = sample index in the file + loops x samples,
// t_device_s = seq / rate, so a recording of a replay holds the same bytes as the file.
#include <memory>

#include "drivers/paced_source.hpp"
#include "drivers/replay/sweep_file.hpp"
#include "drivers/source_uri.hpp"

namespace emalive::drivers {

class ReplaySource : public PacedSource {
 public:
  // Opens the file (throws protocol::FormatError). Rate: options.rate_hz, else the AG50x header,
  // else 200 Hz (AG500).
  explicit ReplaySource(const ReplayOptions& options, std::shared_ptr<Clock> clock = nullptr);
  ~ReplaySource() override;

  PlaybackControl* playback() override { return this; }
  std::uint64_t samples() const { return samples_; }
  const SweepFile& file() const { return *file_; }

 protected:
  bool produce(protocol::AmpFrame& frame) override;
  void doSeek(double seconds) override;

 private:
  ReplaySource(const ReplayOptions& options, std::unique_ptr<SweepFile> file,
               std::shared_ptr<Clock> clock);
  static double chooseRate(const ReplayOptions& options, const SweepFile& file);

  ReplayOptions options_;
  std::unique_ptr<SweepFile> file_;
  std::uint64_t samples_;
  std::uint64_t index_ = 0;
  std::uint64_t loops_ = 0;
};

}  // namespace emalive::drivers
