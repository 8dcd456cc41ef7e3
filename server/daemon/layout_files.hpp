#pragma once
// Sensor layouts by name or path, for serve, record and fake-device:
//   a built-in name (mngu0, ag501-greek: compiled in, also in config/layouts);
//   NAME, found as NAME.json in the layouts folder (data_folders.hpp: $EMALIVE_LAYOUT_DIR, else
//     layouts/ of the config folder: ./config, the installed share folder, the source tree)
//     (ag501-12, ag501-16, ag501-24, wave-8, wave-16, ...);
//   a path to a layout file (anything containing '/' or ending in .json).
#include <string>
#include <vector>

#include "server/core/sim/sensor_layout.hpp"

namespace emalive::server {

// Throws std::runtime_error naming the layout and where it was looked for (or a
// core::LayoutError naming the file and key of a malformed one).
core::SensorLayout loadSensorLayout(const std::string& name_or_path);
// The names loadSensorLayout knows without a path (built-in and in the layouts folder), sorted.
std::vector<std::string> knownLayoutNames();

}  // namespace emalive::server
