#include "server/daemon/builtin_session.hpp"

#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "protocol/formats/amp_stream.hpp"
#include "server/core/sim/session_simulator.hpp"

namespace emalive::server {
namespace {

constexpr int kChannels = 12, kTransmitters = 6, kFrameValues = kChannels * kTransmitters;

std::filesystem::path makePrivateDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "emalive-builtin-XXXXXX").string();
  if (!::mkdtemp(pattern.data()))
    throw std::runtime_error("built-in session: cannot create a temporary folder from " + pattern);
  return pattern;
}

}  // namespace

BuiltinSession::BuiltinSession(const core::SensorLayout& layout, const BuiltinSessionOptions& options)
    : options_(options), layout_name_(layout.name) {
  if (layout.channelCount() != kChannels)
    throw std::runtime_error("built-in session: layout '" + layout.name + "' has " +
                             std::to_string(layout.channelCount()) + " channels; the AG500 has 12");
  core::SimOptions sim;
  sim.seed = options.seed;
  sim.noise_digits = options.noise_digits;
  core::SessionSimulator simulator(layout, sim);
  const std::size_t n = static_cast<std::size_t>(options.seconds * sim.rate_hz + 0.5);
  // The whole forward half in memory (30 s: 1.7 MB) so it can be written backwards too.
  std::vector<float> forward(n * kFrameValues);
  for (std::size_t i = 0; i < n; ++i) {
    const core::SimSample& s = simulator.next();
    for (int k = 0; k < kFrameValues; ++k) forward[i * kFrameValues + k] = static_cast<float>(s.amp[k]);
  }

  dir_ = makePrivateDir();
  amp_ = dir_ / "builtin-session.amp";
  try {
    protocol::SweepHeader h;
    h.format = protocol::SweepFormat::Ag500Amp;
    h.channels = kChannels;
    h.transmitters = kTransmitters;
    h.rate_hz = sim.rate_hz;
    protocol::AmpStreamWriter out(amp_.string(), h);
    for (std::size_t i = 0; i < n; ++i) out.write(&forward[i * kFrameValues]);
    // Backwards without repeating the two turning points, so a loop steps evenly through them.
    for (std::size_t i = n - 1; i-- > 1;) out.write(&forward[i * kFrameValues]);
    out.close();
    samples_ = out.samplesWritten();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    throw;
  }
}

BuiltinSession::~BuiltinSession() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

std::string BuiltinSession::description() const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "built-in demo session: %g s of simulated speech (%s layout, seed %llu, %g ADC digit noise), "
                "forwards then backwards",
                options_.seconds, layout_name_.c_str(), static_cast<unsigned long long>(options_.seed),
                options_.noise_digits);
  return buf;
}

}  // namespace emalive::server
