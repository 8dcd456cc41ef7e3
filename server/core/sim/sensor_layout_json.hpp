#pragma once
// JSON (de)serialisation of SensorLayout (the one place of the simulator that uses nlohmann-json;
// the numeric code stays Eigen-only). Text in, text out: reading files is the caller's job.
//
// {
//   "format": "emalive-sensor-layout", "version": 1,
//   "name": "mngu0", "description": "...",
//   "frame": "autokal_mm",
//   "channels": [
//     {"channel": 1, "name": "T1", "role": "tongue_tip",
//      "rest_position_mm": [47, 0, -45], "rest_axis": [0.94, 0, -0.34]},   // or
//      "rest_angles_deg": [phi, theta] instead of rest_axis
//      optional: "dof": 5 | 6 (default 5), "coil_axis": "x" | "y" | "z" (default "z")
//     ...]
// "frame" is "autokal_mm" (default) or "device_mm".
// }
// "channel" must count 1, 2, 3, ... in order; rest_axis must be non-zero (it is normalised).
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>

#include "server/core/sim/sensor_layout.hpp"

namespace emalive::core {

// A malformed layout. what() reads "<source>: <key>: expected ..., found ...", where key is a
// JSON path such as channels[3].role.
class LayoutError : public std::runtime_error {
 public:
  LayoutError(const std::string& source, const std::string& key, const std::string& expected,
              const std::string& found);
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Parses `text` as one JSON object, for this file and its siblings (head frame, palate); a syntax
// error or a number too large for a double, or a non-object, throws LayoutError naming `source`.
nlohmann::ordered_json parseJsonObject(const std::string& text, const std::string& source);

std::string layoutToJson(const SensorLayout& layout);
// `source` names the text's origin (a file path) in errors.
SensorLayout layoutFromJson(const std::string& text, const std::string& source);

}  // namespace emalive::core
