#pragma once
// The bind pose: the coil positions that correspond to the rest meshes. Chosen as one sample of
// a session, or as the per-coordinate median of its first N samples (robust to a blink of
// tracking noise at the start). Non-finite samples are skipped.
#include <Eigen/Core>

#include <vector>

namespace emalive::core::rig {

// frames: each 3 × sensorCount (mm). Returns the median over frames[0..count-1] per coordinate;
// a coordinate with no finite value becomes NaN.
Eigen::Matrix3Xd medianBindPose(const std::vector<Eigen::Matrix3Xd>& frames, int count);

}  // namespace emalive::core::rig
