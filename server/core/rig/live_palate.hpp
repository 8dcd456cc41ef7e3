#pragma once
// LivePalateEstimator: the palate's midsagittal contour estimated live from the tongue coils, as
// the upper envelope of their head-frame positions (the tongue cannot pass the palate, so every
// coil position lies on or below it, and where the tongue touches the palate the envelope
// reaches it).
//
// Same design as core/solve/palate_contour (PalateTraceAccumulator): bin by x, keep per bin the
// highest point itself (its x and z, not the bin centre, which would bias a sloping palate),
// smooth by Gaussian-weighted local linear regression in x. Made live:
//  - bins are a fixed array over [x_min_mm, x_max_mm): add() is O(1) and allocation-free, so
//    it can run in the 200 Hz processing thread for every tongue coil of every frame;
//  - only coils near the midsagittal plane count (|y| ≤ max_abs_y_mm): a coil rolled onto the
//    side of the tongue sits lower than the midline palate and would only be noise;
//  - snapshot() (a few times a second, by whoever streams it) smooths the current envelope,
//    capped at the highest raw point of the bin and its two neighbours (every sample is on or
//    below the palate; uncapped, the local line extrapolates upwards at a segment's end);
//    version() changes whenever an envelope point rose, so unchanged estimates are not resent.
// The contour spans the covered bins only (no extrapolation); gaps between covered bins are
// bridged by the smoothing when shorter than a few smooth_mm, else the contour is split there
// (segments start a new polyline; see LivePalateSnapshot::segment_starts).
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace emalive::core::rig {

struct LivePalateOptions {
  double x_min_mm = -80.0;     // binned x range, head frame (x anterior, incisor tip at 0)
  double x_max_mm = 10.0;
  double bin_mm = 1.0;
  double max_abs_y_mm = 5.0;   // midsagittal band
  double smooth_mm = 1.5;      // Gaussian sigma of the smoothing (0: raw envelope)
  double max_gap_mm = 6.0;     // longer runs of empty bins split the contour
  // Empty when usable, else what is wrong.
  std::string validate() const;
};

struct LivePalateSnapshot {
  // Smoothed contour, anterior (high x) to posterior, one point per covered bin, y = 0
  // (midsagittal), head frame mm.
  std::vector<Eigen::Vector3d> points_mm;
  std::vector<int> segment_starts;  // index in points_mm where each unbroken piece begins
  std::int64_t samples = 0;         // positions accepted (finite, in the band and range)
  std::int64_t rejected = 0;        // non-finite, off-midline or outside the x range
  int bins_covered = 0;
  double x_min_mm = 0.0, x_max_mm = 0.0;  // covered x extent (0, 0 when empty)
  double coverage = 0.0;            // covered bins / bins spanned by [x_min_mm, x_max_mm]
  std::uint64_t version = 0;
};

class LivePalateEstimator {
 public:
  // Throws std::invalid_argument when options.validate() fails.
  explicit LivePalateEstimator(LivePalateOptions options = {});

  // One coil position (head frame, mm). Allocation-free; NaN positions are rejected.
  void add(const Eigen::Vector3d& p_head_mm);
  // Every column (3 × n, e.g. the tongue coils of one frame).
  void add(const Eigen::Matrix3Xd& coils_head_mm);
  void reset();  // forget everything (e.g. a new speaker, or the head frame changed)

  std::uint64_t version() const { return version_; }
  std::int64_t sampleCount() const { return samples_; }
  // The smoothed contour now. Allocates (out is reused when given).
  void snapshot(LivePalateSnapshot& out) const;
  LivePalateSnapshot snapshot() const;
  // The raw envelope height (top z, mm) of the bin holding x, or NaN when that bin is empty.
  double rawTopAt(double x_mm) const;

  const LivePalateOptions& options() const { return options_; }

 private:
  struct Bin {
    double x = 0.0, z = 0.0;  // the highest point so far
    std::int64_t count = 0;
  };
  int binOf(double x_mm) const;
  LivePalateOptions options_;
  std::vector<Bin> bins_;
  std::int64_t samples_ = 0, rejected_ = 0;
  std::uint64_t version_ = 0;
};

}  // namespace emalive::core::rig
