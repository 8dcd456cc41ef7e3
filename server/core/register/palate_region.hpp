#pragma once
// The part of a maxilla scan that may attract the palate contour.
//
// The contour is the upper envelope of tongue (or trace) coil positions in the midsagittal plane:
// it lies just under the palate vault's midline. Only triangles that (a) lie within band_mm of
// the scan's symmetry plane and (b) face down into the mouth (normal within max_angle_deg of
// "down") may attract it. (a) keeps the lateral teeth and alveolar ridge out of reach; (b) keeps
// out the cast's base and back (which a contour point behind or above the palate would otherwise
// find), and the sides of teeth. "Down" depends on the orientation being tried, so the region is
// selected per start (docs/register.md).
#include <Eigen/Core>
#include <vector>

#include "server/core/register/symmetry_plane.hpp"

namespace emalive::core::registration {

struct PalateRegionOptions {
  double band_mm = 8.0;
  double max_angle_deg = 60.0;
};

// Triangle indices of the region; `down` is a unit vector in the mesh frame.
std::vector<int> selectPalateRegion(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
                                    const Plane& midsagittal, const Eigen::Vector3d& down,
                                    const PalateRegionOptions& options);

}  // namespace emalive::core::registration
