#pragma once
// JSON form of a palate contour (the file `emalive palate` writes; docs/head-frame.md):
// {
//   "format": "emalive-palate", "version": 1,
//   "frame": "head", "convention": "right-handed; mm; x anterior, y left, z up",
//   "head_frame": "biteplate" | "reference_rule", "source": "SWEEP.pos", "sensor": 1,
//   "bin_mm": 1, "smooth_mm": 1.5, "spacing_mm": 1,
//   "samples_used": 4000, "samples_skipped": 0, "x_min_mm": -52, "x_max_mm": -4,
//   "mean_abs_y_mm": 0.8, "length_mm": 63.2,
//   "points_mm": [[x, y, z], ...]   // anterior to posterior, equal arc-length spacing
// }
#include <string>

#include "server/core/solve/palate_contour.hpp"

namespace emalive::core {

struct PalateFile {
  PalateContour contour;
  PalateOptions options;
  std::string head_frame;  // the HeadFrame definition used
  std::string source;
  int sensor = 0;          // 1-based channel
};

std::string palateToJson(const PalateFile& file);
// Throws LayoutError naming source and key.
PalateFile palateFromJson(const std::string& text, const std::string& source);

}  // namespace emalive::core
