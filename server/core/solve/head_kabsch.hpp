#pragma once
// Weighted Kabsch over points and directions: the rotation R and translation t minimising
//   sum_i w_i |R a_i + t - b_i|^2  +  sum_j v_j |R u_j - d_j|^2
// for point pairs (a_i -> b_i) and unit direction pairs (u_j -> d_j). Directions constrain only
// the rotation, so two 5-DOF reference coils (two points and two axes, as on the AG501 glasses)
// fix all six degrees of freedom although their two positions alone leave the roll about the
// line through them free. Direction weights are in mm^2: a direction with weight L^2 counts like
// a point at distance L along it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace emalive::core {

struct KabschInput {
  std::vector<Eigen::Vector3d> from_pts, to_pts;
  std::vector<double> pt_weights;
  std::vector<Eigen::Vector3d> from_dirs, to_dirs;
  std::vector<double> dir_weights;

  void addPoint(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double w) {
    from_pts.push_back(from);
    to_pts.push_back(to);
    pt_weights.push_back(w);
  }
  void addDirection(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double w) {
    from_dirs.push_back(from);
    to_dirs.push_back(to);
    dir_weights.push_back(w);
  }
  void clear() { *this = KabschInput{}; }
};

struct KabschResult {
  bool ok = false;  // false: no point, or the rotation is not determined (rank < 2)
  Eigen::Isometry3d T_to_from = Eigen::Isometry3d::Identity();  // maps `from` into `to`
  double rms_mm = 0;  // weighted rms of the point residuals |R a + t - b|
};

KabschResult weightedKabsch(const KabschInput& in);

}  // namespace emalive::core
