#pragma once
// HeadTracker: per sample, the rigid head transform from the reference coils, the reference fit
// residual, and which reference coils drift from the rigid fit.
//
// Fit: weighted Kabsch of the HeadFrame's template poses (head frame) onto the measured poses
// (Autokal), over points and axes. Drift detection: with three or more valid reference coils each
// coil is checked against the fit of the others (leave-one-out), so a drifting coil cannot hide
// by pulling the fit towards itself; the worst coil beyond the thresholds is flagged and removed,
// and the check repeats while at least three coils remain. The final fit uses the unflagged coils. With exactly two coils a drift cannot be attributed: when
// their distance or relative axis angle departs from the template both are flagged.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "server/core/sim/coil_pose.hpp"
#include "server/core/solve/head_frame.hpp"

namespace emalive::core {

struct HeadFitOptions {
  bool use_axes = true;                 // include the coil axes (needed for two coils)
  double direction_weight_mm2 = 0;      // 0: the HeadFrame's value
  double flag_position_mm = 1.5;        // leave-one-out residual that flags a coil
  double flag_angle_deg = 5.0;          // leave-one-out axis deviation that flags a coil
};

struct HeadFit {
  bool ok = false;  // false: too few valid reference coils to fix the head
  Eigen::Isometry3d T_autokal_head = Eigen::Isometry3d::Identity();
  double residual_mm = 0;      // rms position residual of the coils used in the final fit
  double max_residual_mm = 0;  // largest position residual among them
  int used = 0;                // reference coils in the final fit
  std::uint32_t flagged = 0;   // bit k: references[k] flagged as drifting
  std::uint32_t missing = 0;   // bit k: references[k] had no valid pose
  // Per reference (HeadFrame order): position and axis residual against the final fit.
  std::vector<double> coil_residual_mm, coil_residual_deg;
};

class HeadTracker {
 public:
  explicit HeadTracker(HeadFrame frame, HeadFitOptions options = {});

  // poses: all channels of one sample (Autokal, indexed by 0-based channel).
  HeadFit fit(const std::vector<CoilPose>& poses) const;
  // A pose in the Autokal frame expressed in the head frame of `fit`.
  static CoilPose toHead(const HeadFit& fit, const CoilPose& autokal);

  const HeadFrame& frame() const { return frame_; }

 private:
  // Fit using the references whose bit is set in `use`.
  bool fitSubset(const std::vector<CoilPose>& poses, std::uint32_t use, Eigen::Isometry3d& T) const;
  HeadFrame frame_;
  HeadFitOptions options_;
  double dir_weight_;
};

}  // namespace emalive::core
