#pragma once
// The built-in demo session behind the default source `replay:builtin`.
//
// `emalive serve` without arguments must show something real without any file: it replays a
// deterministic simulated speech session (the core simulator, seed 1, 1 ADC digit of noise)
// through the ordinary replay driver — the simulated device — so the default has the timing and
// the controls (pause, seek, speed, loop) of replaying a recorded .amp file.
//
// The session is written at start into a private temporary folder (mkdtemp, mode 0700) and
// removed when the BuiltinSession is destroyed. It is a palindrome: the simulated seconds
// forwards, then backwards, so that `loop=1` has no jump at the seam.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "drivers/source_uri.hpp"
#include "server/core/sim/sensor_layout.hpp"

namespace emalive::server {

// The replay path that names the built-in session (no .amp file has this name without an
// extension; a file really called so is reached as ./builtin).
inline constexpr const char* kBuiltinReplayPath = "builtin";

struct BuiltinSessionOptions {
  double seconds = 30.0;     // simulated; the file holds twice this (forwards, then backwards)
  std::uint64_t seed = 1;
  double noise_digits = 1.0;
};

class BuiltinSession {
 public:
  // Simulates and writes the session for this layout (12 channels). Throws std::runtime_error
  // when the temporary folder or file cannot be written.
  BuiltinSession(const core::SensorLayout& layout, const BuiltinSessionOptions& options = {});
  ~BuiltinSession();  // removes the folder
  BuiltinSession(const BuiltinSession&) = delete;
  BuiltinSession& operator=(const BuiltinSession&) = delete;

  const std::filesystem::path& ampPath() const { return amp_; }
  std::uint64_t samples() const { return samples_; }
  // One line for the session info: what is being replayed.
  std::string description() const;

 private:
  std::filesystem::path dir_, amp_;
  std::uint64_t samples_ = 0;
  BuiltinSessionOptions options_;
  std::string layout_name_;
};

// True when these replay options name the built-in session.
inline bool isBuiltinReplay(const drivers::ReplayOptions& o) { return o.path == kBuiltinReplayPath; }

}  // namespace emalive::server
