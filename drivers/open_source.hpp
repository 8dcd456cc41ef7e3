#pragma once
// openSource: a source URI (source_uri.hpp) -> the matching FrameSource, not started.
#include <memory>
#include <string_view>

#include "drivers/frame_source.hpp"
#include "drivers/synth/synth_source.hpp"

namespace emalive::drivers {

// What a source may need from the program beyond its URI. drivers/ never links the core
// simulator, so the program that opens a synth: source passes its generator here (the daemon:
// server/daemon/sim_generator.hpp).
struct SourceContext {
  SynthGeneratorFactory synth_generator;  // empty: a synth: URI is an error
};

// Throws SourceUriError naming the wrong part of a bad URI (or a synth: URI without a
// generator), protocol::FormatError for an unreadable replay file.
std::unique_ptr<FrameSource> openSource(std::string_view uri, const SourceContext& context = {});

}  // namespace emalive::drivers
