#pragma once
// The core simulator as the generator of `synth:` sources (drivers never link core). Call
// installSimGenerator() once at program start; openSource("synth:…") then streams a simulated
// speech session of the given layout, deterministic for the URI's seed.
#include "server/core/sim/sensor_layout.hpp"

namespace emalive::server {

// noise in the URI is in normalised amplitude units (1 ADC digit = 1/2500).
void installSimGenerator(const core::SensorLayout& layout);

}  // namespace emalive::server
