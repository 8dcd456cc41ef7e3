#pragma once
// PalateTraceAccumulator: the palate midline contour from a sensor drawn along the palate.
//
// Input: the tracing sensor's positions in the head frame, one per sample (streaming; memory is
// bounded by the contour's length, not the sweep's). The sensor is pressed up against the palate
// but loses contact now and then, so the contour is the upper envelope of the trace:
//  1. bin by x (bin_mm); per bin keep the highest point (its own x, y, z - not the bin centre,
//     which would bias a sloping palate);
//  2. smooth the envelope points by local linear regression in x with a Gaussian kernel
//     (sigma smooth_mm) for y and z;
//  3. resample the smoothed polyline at equal arc length (spacing_mm), anterior to posterior.
// The contour spans the traced x range only (no extrapolation).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace emalive::core {

struct PalateOptions {
  double bin_mm = 1.0;
  double smooth_mm = 1.5;
  double spacing_mm = 1.0;
  int min_points_per_bin = 1;
};

struct PalateContour {
  std::vector<Eigen::Vector3d> points_mm;  // head frame, anterior (high x) to posterior
  int samples_used = 0, samples_skipped = 0;
  double x_min_mm = 0, x_max_mm = 0;
  double mean_abs_y_mm = 0;  // how far off the midline the trace wandered
  double length_mm = 0;      // arc length of the contour
};

class PalateTraceAccumulator {
 public:
  explicit PalateTraceAccumulator(PalateOptions options = {});
  void add(const Eigen::Vector3d& p_head_mm);  // NaN positions are counted as skipped
  std::optional<PalateContour> finish(std::string* why = nullptr) const;

 private:
  struct Bin {
    Eigen::Vector3d top;
    int count = 0;
  };
  PalateOptions options_;
  std::map<long, Bin> bins_;
  int used_ = 0, skipped_ = 0;
  double abs_y_sum_ = 0;
};

}  // namespace emalive::core
