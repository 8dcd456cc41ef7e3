#pragma once
// The mandible's hinge: a pivot and a unit lateral axis in the head frame. Fitted from the jaw
// (lower incisor) coil's path: the path's best-fit plane gives the axis (its normal, oriented to
// +y, the speaker's left), a least-squares circle in that plane gives the pivot (algebraic Kåsa
// fit refined by Gauss–Newton on the geometric distances). The mandible then rotates rigidly
// about the hinge by the signed angle of the coil about it, measured from its bind position.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace emalive::core::rig {

struct JawHinge {
  Eigen::Vector3d pivot_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();

  // Signed rotation (right hand about axis) taking bind_mm to now_mm, projected on the plane
  // normal to the axis.
  double angleRad(const Eigen::Vector3d& bind_mm, const Eigen::Vector3d& now_mm) const;
  // Rigid motion of the mandible for that angle (T_head_mandible, identity at 0).
  Eigen::Isometry3d transform(double angle_rad) const;
};

struct JawHingeFit {
  bool ok = false;
  JawHinge hinge;
  double radius_mm = 0.0;
  double rms_mm = 0.0;      // RMS distance of the path points from the fitted circle
  double arc_deg = 0.0;     // angular extent of the path about the pivot
  std::string message;      // why the fit failed (ok == false)
};

// Needs >= 3 points spread over at least min_arc_deg about the fitted pivot.
JawHingeFit fitJawHinge(const std::vector<Eigen::Vector3d>& path_mm, double min_arc_deg = 3.0);

}  // namespace emalive::core::rig
