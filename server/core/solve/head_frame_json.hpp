#pragma once
// JSON form of a HeadFrame (the file `emalive biteplate` writes and solve/serve/the rig read).
// Documented in docs/head-frame.md:
// {
//   "format": "emalive-head-frame", "version": 1,
//   "convention": "right-handed; mm; x anterior, y left, z up",
//   "definition": "biteplate" | "reference_rule", "origin": "biteplate_front", "source": "...",
//   "direction_weight_mm2": 2500,
//   "references": [ {"channel": 7, "name": "ref_left_ear", "role": "ref_left_ear",
//                    "position_mm": [x, y, z], "axis": [x, y, z], "weight": 1}, ... ],
//   "landmarks_mm": {"biteplate_front": [x, y, z], ...},
//   "quality": {...}   // written for the record, ignored when read
// }
// "channel" is 1-based, as on the device and the command line.
#include <string>

#include "server/core/solve/head_frame.hpp"

namespace emalive::core {

// `quality_json` is inserted verbatim as the "quality" member when non-empty (a JSON object).
std::string headFrameToJson(const HeadFrame& frame, const std::string& quality_json = "");
// Throws LayoutError (server/core/sim/sensor_layout_json.hpp) naming source and key.
HeadFrame headFrameFromJson(const std::string& text, const std::string& source);

}  // namespace emalive::core
