#pragma once
// Placing the mandible scan in the head frame (docs/register.md).
//
// Assumptions: the mandible scan shares the maxilla scan's frame with the teeth in occlusion
// (casts mounted or scanned together, or an intra-oral scan with its bite registration), so the
// maxilla's registration carries the mandible to closed-jaw position, with the occlusal planes
// together. The rig's rest mandible must however match the jaw coil's bind position: the mandible
// is then opened about the rig's jaw hinge (pivot, axis) by the angle that brings its jaw-coil
// site (the lower incisal edge on the midline plus the coil's offset from it) to the bind position
// of the jaw coil. The distance that remains (the hinge is a 1-DOF model) is reported.
#include <Eigen/Geometry>
#include <optional>

namespace emalive::core::registration {

struct MandiblePlacementOptions {
  // Jaw coil minus lower incisal edge, head frame: the coil on the labial face of the lower
  // incisors, below the edge (the demo rig's layout).
  Eigen::Vector3d coil_offset_mm{2.2, 0.0, -4.0};
  double midline_band_mm = 3.0;  // |y| of the vertices searched for the incisal edge
  double front_mm = 15.0;        // ... and their depth behind the most anterior one (incisors, symphysis)
};

struct MandiblePlacement {
  Eigen::Isometry3d T_head_mesh = Eigen::Isometry3d::Identity();
  Eigen::Vector3d incisal_edge_mm = Eigen::Vector3d::Zero();  // head frame (y = 0), after placement
  double hinge_angle_deg = 0;    // opening applied about the hinge
  double coil_residual_mm = 0;   // |coil site - jaw coil| after the rotation (0 without a coil)
  bool found_edge = false;
};

// vertices: mandible scan frame; T_occlusion: scan -> head with the teeth in occlusion (the
// maxilla's registration). Without a jaw coil the mandible stays closed.
MandiblePlacement placeMandible(const Eigen::Matrix3Xd& vertices, const Eigen::Isometry3d& T_occlusion,
                                const std::optional<Eigen::Vector3d>& jaw_coil_mm, const Eigen::Vector3d& pivot_mm,
                                const Eigen::Vector3d& axis, const MandiblePlacementOptions& options = {});

}  // namespace emalive::core::registration
