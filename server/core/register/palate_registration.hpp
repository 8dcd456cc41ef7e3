#pragma once
// Rigid registration of a maxilla scan to a palate contour (head frame): the scan's palate
// surface is fitted to the contour by robust point-to-plane ICP while the scan's symmetry plane
// is mapped onto the head's midsagittal plane (y = mean y of the contour).
//
// Initialisation (the scan comes in any orientation): the symmetry plane fixes the lateral axis
// up to its sign; the in-plane rotation (every 360/rotation_starts deg, both lateral signs) and a
// grid of anteroposterior / vertical shifts of the contour's centroid against the scan's midline
// centroid give the starts. Every start runs a short ICP on the palate region selected for its
// orientation; the best few (trimmed cost) are refined to convergence, with the region
// re-selected for the refined orientation; the lowest cost wins among the fits that are
// anatomically the right way round. A contour alone cannot tell a palate from the same palate
// back to front, so two checks rank fits (at both stages): the arch (ArchWidths: a maxilla is
// U-shaped, narrow at the incisors and wide and open at the molars, so a fit whose front quarter
// is wider than its back quarter is back to front), and the scan's front (incisors) within
// incisor_max_mm of the head origin (the upper incisor tip, or the ref_upper_incisor coil).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "server/core/register/palate_region.hpp"
#include "server/core/register/rigid_icp.hpp"
#include "server/core/register/symmetry_plane.hpp"

namespace emalive::core::registration {

struct PalateRegistrationOptions {
  IcpOptions icp;
  PalateRegionOptions region;
  int rotation_starts = 12;
  std::vector<double> shift_x_mm = {-15, -7.5, 0, 7.5, 15};
  std::vector<double> shift_z_mm = {-8, 0, 8};
  int coarse_iterations = 12;
  int refined_starts = 6;
  int min_contour_points = 8;
  int min_region_triangles = 10;
  double inlier_mm = 2.0;            // a contour point within this distance of the surface is an inlier
  double min_inlier_fraction = 0.6;
  double max_rms_mm = 1.0;           // rms distance of the inliers
  // The head frame's origin is the upper incisor tip (docs/head-frame.md): fits that put the scan's
  // most anterior point farther than this from x = 0 (e.g. back to front) rank after all others.
  double incisor_max_mm = 15.0;
  // Fits whose arch is back to front (ArchWidths::reversed) rank after all others; false: the widths
  // are only reported (to see what the residual alone would choose).
  bool rank_by_arch = true;
  // Lateral extent of a quarter of the arch: the spread between these percentiles of head-frame y.
  double arch_width_percentile = 0.95;
};

// Lateral extents (head-frame y, mm: spread between the (1 - p) and p percentiles of the vertices'
// y) of the front and back quarter of the registered scan's x range. A maxilla the right way round
// has front_mm < back_mm (incisors and canines narrower than the molars); reversed() means back to front.
struct ArchWidths {
  double front_mm = 0, back_mm = 0;
  bool reversed() const { return front_mm > back_mm; }
};

// T_head_mesh: scan frame -> head frame.
ArchWidths archWidths(const Eigen::Matrix3Xd& vertices, const Eigen::Isometry3d& T_head_mesh, double percentile = 0.95);

enum class RegistrationFailure { None, TooFewContourPoints, NoPalateRegion, NotConverged, ResidualTooLarge };

struct FitStats {
  int points = 0, inliers = 0;
  double rms_mm = 0, median_mm = 0, max_mm = 0;  // over all contour points
  double inlier_rms_mm = 0;
};

struct PalateRegistration {
  RegistrationFailure failure = RegistrationFailure::None;
  std::string message;                           // why it failed (empty when ok)
  bool ok() const { return failure == RegistrationFailure::None; }
  Eigen::Isometry3d T_head_mesh = Eigen::Isometry3d::Identity();  // scan frame -> head frame
  FitStats fit;
  SymmetryPlane symmetry;                        // in the scan frame
  int region_triangles = 0;                      // of the winning orientation
  int starts = 0, iterations = 0;
  bool converged = false;
  double origin_distance_mm = 0;                 // head-frame x of the registered scan's most anterior point
  ArchWidths arch;                               // of the registered scan
  bool arch_reversed = false;                    // arch.reversed(): the fit is back to front
  std::string warning;                           // set when no fit the right way round was found (ok() may hold)
  std::vector<double> distance_mm;               // per contour point, after the fit
};

FitStats fitStats(const std::vector<double>& distance_mm, double inlier_mm);

PalateRegistration registerPalate(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
                                  const std::vector<Eigen::Vector3d>& contour_head_mm,
                                  const PalateRegistrationOptions& options = {});

}  // namespace emalive::core::registration
