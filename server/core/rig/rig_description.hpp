#pragma once
// Everything that defines a tongue/jaw rig, as plain data (what a rig file holds, minus the
// mesh file names). Geometry in mm in the head frame: origin at the upper incisor tip, x anterior,
// y left, z up. Field names follow the rig file keys (docs/rig-file.md).
#include "server/core/rig/envelope.hpp"
#include "server/core/rig/hook.hpp"
#include "server/core/rig/spline_ik.hpp"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace emalive::core::rig {

enum class SkinningMethod { Linear, DualQuaternion };

struct HookDescription {
  std::string sensor;        // e.g. "T1"
  std::vector<int> points;   // control point indices
  double strength = 1.0;
  FalloffShape falloff = FalloffShape::None;
  double radius_mm = 0.0;    // falloff radius about the coil's bind position
};

struct CurveDescription {
  int order = 4;
  std::vector<Eigen::Vector3d> points_mm;  // root → tip
  std::vector<double> weights;             // empty: all 1
  int resolution = 12;                     // tessellation points per control point interval
  std::vector<int> jaw_carried;            // un-hooked points that move rigidly with the jaw
};

struct EnvelopeDescription {
  double radius_head_mm = 10.0;
  double radius_tail_mm = 10.0;
  double falloff_mm = 10.0;
  std::vector<BoneEnvelope> per_bone;  // empty: the three values above for every bone
  int max_influences = kMaxInfluences;
};

struct JawDescription {
  std::string sensor = "jaw";  // empty: no jaw
  bool fitted = true;          // fit from a session's jaw coil path; `pivot_mm`/`axis` until then
  Eigen::Vector3d pivot_mm{-85.0, 0.0, -10.0};
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  double min_arc_deg = 3.0;
};

// Tongue collision against the rigid meshes (TongueCollider, SignedDistanceField).
struct CollisionDescription {
  bool enabled = false;
  double margin_mm = 0.5;    // vertices are kept at least this far outside
  double falloff_mm = 1.0;   // width of the smooth clamp of the push depth
  int rings = 2;             // passes propagating pushes to 1-ring neighbours
  double ring_decay = 0.5;   // fraction carried per ring, [0, 1)
  double voxel_mm = 1.0;     // SDF grid spacing
  double reach_mm = 20.0;    // SDF grid: the meshes' region within the tongue's rest box + this
  bool maxilla = true;       // collide with the maxilla (rigid with the head)
  bool mandible = true;      // collide with the mandible (moves by T_head_mandible)
  bool keep_rest_contact = true;  // rest-pose contact is the rest shape (CollisionSettings)
};

// Coil pins (CoilPins): the skinned surface is corrected so that it passes through the tongue
// coils. Off unless the rig file has a `pins` section.
struct PinDescription {
  bool enabled = false;
  double radius_mm = 20.0;           // support radius of each pin's correction
  // Bind-time coil-surface gap closed, at most. 0 (default): the bind pose is the rest mesh, as
  // in the paper; > 0 fits the mesh locally onto coils that registration left off its surface.
  double snap_mm = 0.0;
  std::vector<std::string> sensors;  // pinned coils; empty: every hook sensor
};

struct RigDescription {
  CurveDescription curve;
  std::vector<HookDescription> hooks;
  ChainSettings chain;
  EnvelopeDescription envelope;
  SkinningMethod skinning = SkinningMethod::Linear;
  JawDescription jaw;
  CollisionDescription collision;
  PinDescription pins;
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitY();  // bones' X axes (roll reference)
  // Coil positions matching the rest meshes; when given, the rig starts bound to them.
  std::vector<std::pair<std::string, Eigen::Vector3d>> bind_pose_mm;

  // Empty when consistent; else the first problem, naming the field as in the rig file
  // (e.g. "hooks[1].points[0]: index 9 outside 0..6").
  std::string validate() const;
};

}  // namespace emalive::core::rig
