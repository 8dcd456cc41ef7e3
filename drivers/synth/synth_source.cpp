#include "drivers/synth/synth_source.hpp"

#include <mutex>

namespace emalive::drivers {
namespace {

std::mutex& factoryMutex() {
  static std::mutex m;
  return m;
}
SynthGeneratorFactory& factorySlot() {
  static SynthGeneratorFactory f;
  return f;
}

}  // namespace

void setSynthGeneratorFactory(SynthGeneratorFactory factory) {
  std::lock_guard<std::mutex> lock(factoryMutex());
  factorySlot() = std::move(factory);
}

SynthGeneratorFactory synthGeneratorFactory() {
  std::lock_guard<std::mutex> lock(factoryMutex());
  return factorySlot();
}

SynthSource::SynthSource(const SynthOptions& options, SynthGenerator generator,
                         std::shared_ptr<Clock> clock)
    : PacedSource(options.rate_hz, options.speed, std::move(clock)), generator_(std::move(generator)) {}

SynthSource::~SynthSource() { stop(); }

bool SynthSource::produce(protocol::AmpFrame& frame) {
  frame.valid_mask = 0x0FFF;
  if (!generator_(frame)) return false;
  frame.seq = k_;
  frame.t_device_s = static_cast<double>(k_) / rateHz();
  ++k_;
  return true;
}

}  // namespace emalive::drivers
