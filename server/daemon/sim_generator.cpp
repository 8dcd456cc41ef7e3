#include "server/daemon/sim_generator.hpp"

#include <memory>

#include "drivers/synth/synth_source.hpp"
#include "server/core/sim/session_simulator.hpp"

namespace emalive::server {

void installSimGenerator(const core::SensorLayout& layout) {
  drivers::setSynthGeneratorFactory([layout](const drivers::SynthOptions& o) -> drivers::SynthGenerator {
    core::SimOptions sim;
    sim.seed = o.seed;
    sim.noise_digits = o.noise * core::kAdcDigitsPerUnit;
    sim.rate_hz = o.rate_hz;
    auto simulator = std::make_shared<core::SessionSimulator>(layout, sim);
    return [simulator](protocol::AmpFrame& frame) {
      const core::SimSample& s = simulator->next();
      const std::size_t n = std::min<std::size_t>(s.amp.size(), frame.amp.size());
      for (std::size_t i = 0; i < n; ++i) frame.amp[i] = static_cast<float>(s.amp[i]);
      frame.valid_mask = 0x0FFF;
      return true;
    };
  });
}

}  // namespace emalive::server
