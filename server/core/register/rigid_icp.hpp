#pragma once
// Rigid point-to-plane ICP with IRLS robust weights, plus optional fixed-plane rows.
//
// Solves for S (source frame -> surface frame) minimising
//   sum_i w_i (n_i . (S c_i - q_i))^2  +  lambda sum_k (m . (S g_k) - d)^2
// where q_i is the closest point of S c_i on the surface, n_i that triangle's normal, w_i the
// robust weight of the point-to-surface distance |S c_i - q_i| at scale sigma, and the second sum pins points g_k onto the fixed plane (m, d) (used to
// map the head's midsagittal plane onto the scan's symmetry plane). Each step linearises S by a
// small rotation and translation applied on the left (Gauss-Newton, 6x6 normal equations with
// a tiny Levenberg damping).
// Scale: sigma_k = max(sigma_floor_mm, min(sigma_start_mm * sigma_decay^k, 1.4826 median d)):
// a wide start lets a rough pose pull in; the schedule then shrinks sigma to the floor even when
// outliers on one side (tongue samples that never reached the palate) inflate the median, which
// would otherwise hold the fit at a least-squares compromise. Matches farther than max_match_mm get weight 0; a match whose
// triangle faces away from the source point's side is still used: the surface is the palate
// region only, selected by normals beforehand.
#include <Eigen/Geometry>
#include <vector>

#include "server/core/register/robust_loss.hpp"
#include "server/core/register/surface_index.hpp"
#include "server/core/register/symmetry_plane.hpp"

namespace emalive::core::registration {

struct IcpOptions {
  RobustLoss loss = RobustLoss::Tukey;
  int max_iterations = 60;
  double sigma_start_mm = 4.0;
  double sigma_decay = 0.7;
  double sigma_floor_mm = 0.5;          // about the noise of a coil envelope; Tukey then cuts at 2.3 mm
  double max_match_mm = 15.0;
  double plane_weight = 1.0;            // lambda
  double converged_step_mm = 1e-5;      // translation step, and rotation step x 100 mm
};

struct PlaneRows {
  Plane plane;                          // in the surface frame
  std::vector<Eigen::Vector3d> points;  // g_k in the source frame
};

struct IcpResult {
  Eigen::Isometry3d S = Eigen::Isometry3d::Identity();  // source -> surface
  bool converged = false;
  int iterations = 0;
  double sigma_mm = 0;                  // final robust scale
  std::vector<double> distance_mm;      // per source point: distance of S c_i to the surface
  std::vector<double> weight;           // final robust weights
  double cost = 0;                      // sum_i min(d_i^2, cap^2), cap = 1.5 mm: comparable across starts
};

IcpResult rigidIcp(const std::vector<Eigen::Vector3d>& source, const SurfaceIndex& surface,
                   const Eigen::Isometry3d& start, const IcpOptions& options, const PlaneRows* plane_rows = nullptr);

}  // namespace emalive::core::registration
