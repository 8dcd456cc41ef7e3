#pragma once
// The core simulator behind the simulated sources (drivers never link core):
//   synth:…          a live simulated speech session (core::SessionSimulator), deterministic per seed;
//   replay:builtin…  the built-in demo session (BuiltinSession) through the ordinary replay driver.
// Used by serve, record and fake-device, so every command accepts the same URIs.
#include <memory>
#include <string_view>

#include "drivers/frame_source.hpp"
#include "drivers/synth/synth_source.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/builtin_session.hpp"

namespace emalive::server {

// The generator factory of synth: sources (drivers::SourceContext). layout: the sensor layout to
// simulate; nullptr = the URI's layout= parameter (a built-in layout name). Noise in the URI is
// in normalised amplitude units (1 ADC digit = 1/2500).
drivers::SynthGeneratorFactory simGeneratorFactory(const core::SensorLayout* layout = nullptr);

// drivers::openSource plus replay:builtin, whose file `builtin` then owns: it must outlive the
// source. layout as above (nullptr = mngu0 for the built-in session). Throws what openSource
// throws, and std::runtime_error when the built-in session cannot be written.
std::unique_ptr<drivers::FrameSource> openSimulatedOrDeviceSource(std::string_view uri, const core::SensorLayout* layout,
                                                                  std::unique_ptr<BuiltinSession>& builtin);

}  // namespace emalive::server
