#include "drivers/synth/synth_source.hpp"

namespace emalive::drivers {

SynthSource::SynthSource(const SynthOptions& options, SynthGenerator generator,
                         std::shared_ptr<Clock> clock)
    : PacedSource(options.rate_hz, options.speed, std::move(clock)), generator_(std::move(generator)) {
  SourceDevice d = ag500LinkDevice("synth (simulated AG500 session, layout " + options.layout + ")", "");
  d.nominal_rate_hz = options.rate_hz;
  setDevice(std::move(d));
}

SynthSource::~SynthSource() { stop(); }

bool SynthSource::produce(protocol::Frame& frame) {
  frame.valid_mask = 0x0FFF;
  if (!generator_(frame)) return false;
  frame.seq = k_;
  frame.t_device_s = static_cast<double>(k_) / rateHz();
  ++k_;
  return true;
}

}  // namespace emalive::drivers
