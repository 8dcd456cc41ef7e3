#pragma once
// The midsagittal plane of a scan: its plane of bilateral symmetry.
//
// Dental casts are close to mirror-symmetric about the midsagittal plane, and the palate contour
// lies in the head's midsagittal plane; mapping one plane onto the other fixes the three degrees
// of freedom (lateral shift, roll, yaw) that a midline contour alone barely constrains (a lateral
// shift of the contour along the vault changes its distance to the surface only to second order).
//
// Method: candidate planes through the centroid normal to each principal axis (and tilted by
// +-15 deg about the other two), each refined by a mirror fit: reflect sample vertices in the
// plane, take their closest points on the surface, fit the plane through the midpoints of
// (vertex, closest point) pairs (weighted PCA, far pairs dropped), repeat. The candidate with
// the smallest trimmed mirror distance wins.
#include <Eigen/Core>

#include "server/core/register/surface_index.hpp"

namespace emalive::core::registration {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // unit
  double offset_mm = 0;                               // plane: normal . x = offset
  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset_mm; }
  Eigen::Vector3d reflect(const Eigen::Vector3d& p) const { return p - 2.0 * signedDistance(p) * normal; }
};

struct SymmetryPlane {
  Plane plane;
  double mirror_rms_mm = 0;  // trimmed (best 80 %) rms distance of reflected samples to the surface
};

// `surface` must index all triangles of the mesh whose vertices are given.
SymmetryPlane estimateSymmetryPlane(const Eigen::Matrix3Xd& vertices, const SurfaceIndex& surface,
                                    int max_samples = 600);

}  // namespace emalive::core::registration
