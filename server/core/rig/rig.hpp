#pragma once
// The articulatory rig of Steiner, Richmond & Ouni (2013): a NURBS curve under the tongue
// surface whose control points are hooked to the tongue coils, a bone chain following it by
// Blender's spline IK, the tongue mesh skinned to the chain by baked envelope weights, and the
// mandible rotating about a hinge tracking the lower-incisor coil. Beyond the paper: coil pins
// (the surface passes through the tongue coils) and collision with the palate and teeth.
//
// Set-up (constructor, bind, setJawHinge) may throw RigError; evaluate() never throws and never
// allocates once `out` came from makeFrame().
#include "server/core/rig/arc_length_polyline.hpp"
#include "server/core/rig/coil_pins.hpp"
#include "server/core/rig/envelope.hpp"
#include "server/core/rig/jaw_hinge.hpp"
#include "server/core/rig/nurbs_curve.hpp"
#include "server/core/rig/rig_description.hpp"
#include "server/core/rig/skinning.hpp"
#include "server/core/rig/spline_ik.hpp"
#include "server/core/rig/tongue_collider.hpp"
#include "server/core/rig/tri_mesh.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <atomic>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace emalive::core::rig {

// One evaluated frame. Tongue vertices are in the rest mesh's order.
struct RigFrame {
  Eigen::Matrix3Xf tongue_pos_mm;
  Eigen::Matrix3Xf tongue_normals;
  Eigen::Isometry3d T_head_mandible = Eigen::Isometry3d::Identity();
  double jaw_angle_rad = 0.0;
  std::vector<BonePose> bones;
  Eigen::Matrix3Xd control_points_mm;
  // Collision pass (zero when the rig has none): vertices pushed out of the palate/teeth,
  // vertices moved in all (with propagation), deepest penetration before correction (mm).
  int collision_pushed_vertices = 0;
  int collision_moved_vertices = 0;
  float collision_max_penetration_mm = 0.0f;
  // Coil pins (zero when the rig has none): the largest anchor residual corrected (mm).
  float pin_max_correction_mm = 0.0f;
};

class Rig {
 public:
  // Throws RigError when the description is inconsistent or an envelope misses a vertex.
  // The tongue's normals are computed from its triangles when absent.
  Rig(RigDescription description, TriMesh tongue);
  // With the rigid meshes (either may be empty), needed when description.collision.enabled:
  // their signed distance fields are built here (RigError when a mesh collision asks for is
  // missing or its field cannot be built). To build them elsewhere, construct without collision
  // and use makeCollider / setCollider.
  Rig(RigDescription description, TriMesh tongue, const TriMesh& maxilla, const TriMesh& mandible);

  const RigDescription& description() const { return description_; }
  // The coils the rig reads, in slot order (hook sensors in order of appearance, then the jaw).
  const std::vector<std::string>& sensorNames() const { return sensors_; }
  int sensorIndex(std::string_view name) const;  // -1 when unused
  int jawSlot() const { return jaw_slot_; }
  const TriMesh& tongueRest() const { return tongue_; }
  const SkinWeights& weights() const { return weights_; }
  const SplineIkChain& chain() const { return chain_; }
  // The collision pass, or nullptr when there is none (description().collision disabled, or a
  // collider not yet installed by setCollider).
  const TongueCollider* collider() const { return collide_ ? &collider_ : nullptr; }
  // Builds the collision pass that description.collision asks for, against these rigid meshes,
  // for this rest tongue (pass the rig's tongueRest()): the signed distance fields, set-up work
  // of ~1 s for the demo meshes. A pure function of its inputs, so a caller may run it on another
  // thread while the rig runs without collision, then install the result with setCollider.
  // `cancel` (may be null), once true, makes it throw RigError soon. Throws RigError as the
  // constructor does for a missing or broken mesh.
  static TongueCollider makeCollider(const RigDescription& description, const TriMesh& tongue,
                                     const TriMesh& maxilla, const TriMesh& mandible,
                                     const std::atomic<bool>* cancel = nullptr);
  // Installs a collider (from makeCollider with this rig's tongue): collider() is non-null after.
  void setCollider(TongueCollider collider);
  // The coil pins of the current bind, or nullptr when description().pins is disabled or the
  // rig is not bound.
  const CoilPins* pins() const { return pins_.empty() ? nullptr : &pins_; }

  // Binds: these coil positions (3 × sensorCount, mm) correspond to the rest meshes. Throws
  // RigError on a non-finite coordinate. Re-binding is allowed at any time.
  void bind(const Eigen::Matrix3Xd& coils_mm);
  void bind(const std::map<std::string, Eigen::Vector3d>& coils_mm);  // must name every slot
  bool isBound() const { return bound_; }
  const Eigen::Matrix3Xd& bindPose() const { return bind_mm_; }

  const JawHinge& jawHinge() const { return hinge_; }
  void setJawHinge(const JawHinge& hinge);
  // Fits the hinge from the jaw coil's path and uses it when the fit succeeds.
  JawHingeFit fitJaw(const std::vector<Eigen::Vector3d>& jaw_path_mm);

  // A frame with every buffer sized for evaluate() (which re-sizes any other frame once).
  RigFrame makeFrame() const;
  // Poses the rig for these coil positions (3 × sensorCount, mm, head frame). A non-finite coil
  // holds its last finite position. Before bind() the rig stays at rest. Allocation-free.
  void evaluate(const Eigen::Matrix3Xd& coils_mm, RigFrame& out);
  // Convenience: coils by name (missing names hold their last position). Allocation-free.
  void evaluate(const std::map<std::string, Eigen::Vector3d>& coils_mm, RigFrame& out);

 private:
  RigDescription description_;
  TriMesh tongue_;
  std::vector<std::string> sensors_;
  int jaw_slot_ = -1;
  NurbsCurve curve_;
  Eigen::Matrix3Xd rest_points_;
  ArcLengthPolyline rest_polyline_, polyline_;
  SplineIkChain chain_;
  SkinWeights weights_;
  LinearBlendSkinner lbs_;
  DualQuaternionSkinner dqs_;
  std::vector<SkinMatrix> matrices_;
  JawHinge hinge_;
  bool bound_ = false;
  Eigen::Matrix3Xd bind_mm_;
  Eigen::Matrix3Xd last_mm_;     // last finite coil positions
  Eigen::Matrix3Xd scratch_mm_;  // for the by-name evaluate
  std::vector<std::vector<double>> hook_factor_;  // [hook][k] factor of hook.points[k]
  std::vector<bool> jaw_carried_;
  bool collide_ = false;
  TongueCollider collider_;
  CoilPins pins_;  // rebuilt at every bind
};

}  // namespace emalive::core::rig
