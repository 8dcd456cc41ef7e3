#pragma once
// Sensor layouts by name or path, for serve, record and fake-device:
//   a built-in name (mngu0, ag501-greek: compiled in, also in config/layouts);
//   NAME, found as NAME.json in the layouts folder (data_folders.hpp: $EMALIVE_LAYOUT_DIR, else
//     layouts/ of the config folder: ./config, the installed share folder, the source tree)
//     (ag501-12, ag501-16, ag501-24, wave-8, wave-16, ...);
//   a path to a layout file (anything containing '/' or ending in .json).
#include <stdexcept>
#include <string>
#include <vector>

#include "server/core/sim/sensor_layout.hpp"

namespace emalive::server {

// A name that is no built-in layout and no file in the layouts folder (a usage error for the CLI).
struct UnknownLayoutError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws UnknownLayoutError naming the layout, the known names and where it was looked for;
// protocol::FormatError for an unreadable file, core::LayoutError naming the file and key of a
// malformed one.
core::SensorLayout loadSensorLayout(const std::string& name_or_path);
// The names loadSensorLayout knows without a path (built-in and in the layouts folder), sorted.
std::vector<std::string> knownLayoutNames();

}  // namespace emalive::server
