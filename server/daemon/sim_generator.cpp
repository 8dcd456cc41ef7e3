#include "server/daemon/sim_generator.hpp"

#include <cmath>
#include <optional>
#include <string>

#include "drivers/open_source.hpp"
#include "drivers/replay/replay_source.hpp"
#include "drivers/source_uri.hpp"
#include "drivers/synth/synth_source.hpp"
#include "protocol/frame.hpp"
#include "server/core/sim/session_simulator.hpp"

namespace emalive::server {
namespace {

core::SensorLayout layoutNamed(const std::string& name) {
  std::optional<core::SensorLayout> layout = core::builtinLayout(name);
  if (!layout) throw drivers::SourceUriError("synth: unknown layout '" + name + "'");
  if (layout->channelCount() != protocol::kAg500Channels)
    throw drivers::SourceUriError("synth: layout '" + name + "' does not have 12 channels");
  return *layout;
}

}  // namespace

drivers::SynthGeneratorFactory simGeneratorFactory(const core::SensorLayout* layout) {
  std::optional<core::SensorLayout> fixed;
  if (layout) fixed = *layout;
  return [fixed](const drivers::SynthOptions& o) -> drivers::SynthGenerator {
    core::SimOptions so;
    so.seed = o.seed;
    so.noise_digits = o.noise * core::kAdcDigitsPerUnit;
    so.rate_hz = o.rate_hz;
    auto sim = std::make_shared<core::SessionSimulator>(fixed ? *fixed : layoutNamed(o.layout), so);
    return [sim](protocol::Frame& f) {
      const core::SimSample& s = sim->next();
      f.valid_mask = 0;
      const int channels = std::min<int>(protocol::kAg500Channels, int(s.amp.size()) / protocol::kAg500Transmitters);
      for (int c = 0; c < channels; ++c) {
        bool ok = true;
        for (int t = 0; t < protocol::kAg500Transmitters; ++t) {
          const double v = s.amp[static_cast<std::size_t>(protocol::kAg500Transmitters * c + t)];
          f.amp[protocol::kAg500Transmitters * c + t] = static_cast<float>(v);
          ok = ok && std::isfinite(v);
        }
        if (ok) f.valid_mask |= static_cast<std::uint16_t>(1u << c);
      }
      return true;
    };
  };
}

std::unique_ptr<drivers::FrameSource> openSimulatedOrDeviceSource(std::string_view uri, const core::SensorLayout* layout,
                                                                  std::unique_ptr<BuiltinSession>& builtin) {
  const drivers::SourceSpec spec = drivers::parseSourceUri(uri);
  if (const auto* r = std::get_if<drivers::ReplayOptions>(&spec); r && isBuiltinReplay(*r)) {
    builtin = std::make_unique<BuiltinSession>(layout ? *layout : layoutNamed("mngu0"));
    drivers::ReplayOptions o = *r;
    o.path = builtin->ampPath().string();
    return std::make_unique<drivers::ReplaySource>(o);
  }
  drivers::SourceContext context;
  context.synth_generator = simGeneratorFactory(layout);
  return drivers::openSource(uri, context);
}

}  // namespace emalive::server
