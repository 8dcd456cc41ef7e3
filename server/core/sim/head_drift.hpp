#pragma once
// HeadDrift: slow rigid head motion shared by every coil on the head, as a pure function of time
// (constant memory, seekable). Each rotation angle (roll, pitch, yaw about a pivot near the
// atlanto-occipital joint) and each translation component is a sum of two sinusoids at
// 0.02-0.2 Hz with amplitudes of 0.5-1.5 deg and 0.5-2 mm, written as A (sin(w t + p) - sin p)
// so the head starts at its rest pose: drift(0) = identity.
#include <Eigen/Geometry>
#include <cstdint>

namespace emalive::core {

class HeadDrift {
 public:
  // pivot_head_mm: rotation centre in the head frame.
  HeadDrift(std::uint64_t seed, const Eigen::Vector3d& pivot_head_mm, double scale = 1.0);
  // The drift as a transform of head-frame points: p_drifted = at(t) * p.
  Eigen::Isometry3d at(double t_s) const;

 private:
  struct Wave {
    double amp, omega, phase;
  };
  static double eval(const Wave* w, double t);
  Wave rot_[3][2];    // deg
  Wave trans_[3][2];  // mm
  Eigen::Vector3d pivot_;
};

}  // namespace emalive::core
