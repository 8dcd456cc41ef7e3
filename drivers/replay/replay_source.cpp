#include "drivers/replay/replay_source.hpp"

#include <cmath>

namespace emalive::drivers {
namespace {

std::unique_ptr<SweepFile> openFile(const std::string& path) {
  return std::make_unique<SweepFile>(path);
}

}  // namespace

double ReplaySource::chooseRate(const ReplayOptions& options, const SweepFile& file) {
  if (options.rate_hz > 0.0) return options.rate_hz;
  if (file.rateHz() > 0.0) return file.rateHz();
  return protocol::kAg500RateHz;
}

ReplaySource::ReplaySource(const ReplayOptions& options, std::shared_ptr<Clock> clock)
    : ReplaySource(options, openFile(options.path), std::move(clock)) {}

ReplaySource::ReplaySource(const ReplayOptions& options, std::unique_ptr<SweepFile> file,
                           std::shared_ptr<Clock> clock)
    : PacedSource(chooseRate(options, *file), options.speed, std::move(clock)),
      options_(options),
      file_(std::move(file)),
      samples_(file_->samples()) {
  doSeek(options.start_s);
}

ReplaySource::~ReplaySource() { stop(); }

bool ReplaySource::produce(protocol::AmpFrame& frame) {
  if (index_ >= samples_) {
    if (!options_.loop || samples_ == 0) return false;
    index_ = 0;
    ++loops_;
  }
  file_->read(index_, frame);
  frame.seq = loops_ * samples_ + index_;
  frame.t_device_s = static_cast<double>(frame.seq) / rateHz();
  ++index_;
  return true;
}

void ReplaySource::doSeek(double seconds) {
  double at = std::llround(seconds * rateHz());
  index_ = at >= static_cast<double>(samples_) ? samples_ : static_cast<std::uint64_t>(at);
}

}  // namespace emalive::drivers
