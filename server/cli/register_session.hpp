#pragma once
// `emalive register --palate SESSION`: the palate contour estimated from a session's tongue coils
// (the upper envelope of T1..T4 in the head frame, as the seed paper's convex hull of the tongue
// samples; core::PalateTraceAccumulator), and the jaw coil's bind position. Head correction as in
// `emalive palate`: --head-frame HEADFRAME.json, else the reference rule on the first sample with
// every reference coil present (head_cli_support.hpp).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "server/core/solve/palate_contour.hpp"

namespace emalive::cli {

struct SessionContourOptions {
  std::string layout;      // NAME|FILE.json; empty: layout.json beside the session
  std::string head_frame;  // HEADFRAME.json; empty: the reference rule
  core::PalateOptions palate;
  int bind_samples = 200;  // jaw coil bind position: median of the first N samples with a pose
};

struct SessionContour {
  core::PalateContour contour;
  std::optional<Eigen::Vector3d> jaw_coil_mm;  // head frame; none when the layout has no jaw coil
  int samples = 0, unfit = 0;
  int tongue_coils = 0;
};

// Throws UsageError (no layout, no tongue coil, no references) or DataError (no contour).
SessionContour contourFromSession(const std::string& session, const SessionContourOptions& options);

}  // namespace emalive::cli
