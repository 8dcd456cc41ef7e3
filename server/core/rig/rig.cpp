#include "server/core/rig/rig.hpp"

#include "server/core/rig/rig_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace emalive::core::rig {

namespace {
int addSensor(std::vector<std::string>& sensors, const std::string& name) {
  auto it = std::find(sensors.begin(), sensors.end(), name);
  if (it != sensors.end()) return static_cast<int>(it - sensors.begin());
  sensors.push_back(name);
  return static_cast<int>(sensors.size()) - 1;
}
}  // namespace

Rig::Rig(RigDescription description, TriMesh tongue)
    : Rig(std::move(description), std::move(tongue), TriMesh{}, TriMesh{}) {}

Rig::Rig(RigDescription description, TriMesh tongue, const TriMesh& maxilla,
         const TriMesh& mandible)
    : description_(std::move(description)), tongue_(std::move(tongue)) {
  if (std::string m = description_.validate(); !m.empty()) throw RigError("rig: " + m);
  if (std::string m = checkMesh(tongue_, "tongue"); !m.empty()) throw RigError(m);
  if (tongue_.normals.cols() == 0)
    tongue_.normals = vertexNormals(tongue_.positions_mm, tongue_.triangles);

  for (const HookDescription& h : description_.hooks) addSensor(sensors_, h.sensor);
  if (!description_.jaw.sensor.empty()) jaw_slot_ = addSensor(sensors_, description_.jaw.sensor);

  const CurveDescription& cd = description_.curve;
  const int n = static_cast<int>(cd.points_mm.size());
  rest_points_.resize(3, n);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    rest_points_.col(i) = cd.points_mm[i];
    if (!cd.weights.empty()) w[i] = cd.weights[i];
  }
  curve_ = NurbsCurve(cd.order, rest_points_, w);
  rest_polyline_.reserve(n, cd.resolution);
  rest_polyline_.rebuild(curve_);
  polyline_ = rest_polyline_;
  jaw_carried_.assign(n, false);
  for (int i : cd.jaw_carried) jaw_carried_[i] = true;

  const int bones = description_.chain.bone_count;
  chain_ = SplineIkChain(evenJointsOnCurve(rest_polyline_, bones), description_.lateral.normalized(),
                         description_.chain);
  chain_.bindCurveParameters(rest_polyline_);  // no-op unless chain.curve_parameter_joints
  std::vector<BoneEnvelope> env = description_.envelope.per_bone;
  if (env.empty())
    env.assign(bones, BoneEnvelope{description_.envelope.radius_head_mm,
                                   description_.envelope.radius_tail_mm,
                                   description_.envelope.falloff_mm, 1.0});
  weights_ = bakeEnvelopeWeights(tongue_.positions_mm, chain_.rest(), env,
                                 description_.envelope.max_influences);
  if (description_.skinning == SkinningMethod::Linear)
    lbs_ = LinearBlendSkinner(tongue_.positions_mm, tongue_.normals, weights_, bones);
  else
    dqs_ = DualQuaternionSkinner(tongue_.positions_mm, tongue_.normals, weights_, bones);
  matrices_.resize(bones);

  hinge_.pivot_mm = description_.jaw.pivot_mm;
  hinge_.axis = description_.jaw.axis.normalized();

  const int slots = static_cast<int>(sensors_.size());
  bind_mm_ = Eigen::Matrix3Xd::Zero(3, slots);
  last_mm_ = bind_mm_;
  scratch_mm_ = bind_mm_;
  hook_factor_.resize(description_.hooks.size());
  for (std::size_t h = 0; h < description_.hooks.size(); ++h)
    hook_factor_[h].assign(description_.hooks[h].points.size(), 0.0);

  if (description_.collision.enabled) setCollider(makeCollider(description_, tongue_, maxilla, mandible));

  if (!description_.bind_pose_mm.empty()) {
    std::map<std::string, Eigen::Vector3d> pose(description_.bind_pose_mm.begin(),
                                                description_.bind_pose_mm.end());
    bind(pose);
  }
}

int Rig::sensorIndex(std::string_view name) const {
  for (std::size_t i = 0; i < sensors_.size(); ++i)
    if (sensors_[i] == name) return static_cast<int>(i);
  return -1;
}

void Rig::bind(const Eigen::Matrix3Xd& coils_mm) {
  if (coils_mm.cols() != static_cast<Eigen::Index>(sensors_.size()))
    throw RigError("bind pose has " + std::to_string(coils_mm.cols()) + " coils, the rig reads " +
                   std::to_string(sensors_.size()));
  for (Eigen::Index s = 0; s < coils_mm.cols(); ++s)
    if (!coils_mm.col(s).allFinite())
      throw RigError("bind pose of coil " + sensors_[s] + " is not finite");
  bind_mm_ = coils_mm;
  last_mm_ = coils_mm;
  for (std::size_t h = 0; h < description_.hooks.size(); ++h) {
    const HookDescription& hd = description_.hooks[h];
    const Eigen::Vector3d centre = bind_mm_.col(sensorIndex(hd.sensor));
    for (std::size_t k = 0; k < hd.points.size(); ++k) {
      const double d = (rest_points_.col(hd.points[k]) - centre).norm();
      hook_factor_[h][k] = hookFactor(hd.falloff, hd.strength, hd.radius_mm, d);
    }
  }
  if (description_.pins.enabled) {
    std::vector<int> slots;
    if (description_.pins.sensors.empty())
      for (const HookDescription& h : description_.hooks) {
        const int s = sensorIndex(h.sensor);
        if (std::find(slots.begin(), slots.end(), s) == slots.end()) slots.push_back(s);
      }
    for (const std::string& name : description_.pins.sensors) slots.push_back(sensorIndex(name));
    pins_ = CoilPins(tongue_, slots, bind_mm_, {description_.pins.radius_mm, description_.pins.snap_mm});
  }
  bound_ = true;
}

void Rig::bind(const std::map<std::string, Eigen::Vector3d>& coils_mm) {
  Eigen::Matrix3Xd m(3, sensors_.size());
  for (std::size_t s = 0; s < sensors_.size(); ++s) {
    auto it = coils_mm.find(sensors_[s]);
    if (it == coils_mm.end()) throw RigError("bind pose lacks coil " + sensors_[s]);
    m.col(s) = it->second;
  }
  bind(m);
}

TongueCollider Rig::makeCollider(const RigDescription& description, const TriMesh& tongue,
                                 const TriMesh& maxilla, const TriMesh& mandible,
                                 const std::atomic<bool>* cancel) {
  const CollisionDescription& c = description.collision;
  // The fields cover the meshes only where the tongue can get: its rest box grown by reach_mm.
  SdfOptions o;
  o.voxel_mm = c.voxel_mm;
  o.padding_mm = c.margin_mm + c.falloff_mm + 2.0 * c.voxel_mm;
  o.clip_min_mm = tongue.positions_mm.rowwise().minCoeff().cast<double>().array() - c.reach_mm;
  o.clip_max_mm = tongue.positions_mm.rowwise().maxCoeff().cast<double>().array() + c.reach_mm;
  o.cancel = cancel;
  auto field = [&](bool wanted, const TriMesh& mesh, const char* name) {
    if (!wanted) return SignedDistanceField();
    if (mesh.triangleCount() == 0)
      throw RigError(std::string("collision.meshes: ") + name + " requested but the rig has no " +
                     name + " mesh");
    if (std::string m = checkMesh(mesh, name); !m.empty()) throw RigError(m);
    try {
      return SignedDistanceField(mesh, o);
    } catch (const RigError& e) {
      throw RigError(std::string("collision: ") + name + ": " + e.what());
    }
  };
  CollisionSettings s;
  s.margin_mm = c.margin_mm;
  s.falloff_mm = c.falloff_mm;
  s.rings = c.rings;
  s.ring_decay = c.ring_decay;
  s.keep_rest_contact = c.keep_rest_contact;
  return TongueCollider(tongue, field(c.maxilla, maxilla, "maxilla"), field(c.mandible, mandible, "mandible"), s);
}

void Rig::setCollider(TongueCollider collider) {
  collider_ = std::move(collider);
  collide_ = true;
}

void Rig::setJawHinge(const JawHinge& hinge) {
  if (!hinge.pivot_mm.allFinite() || !hinge.axis.allFinite() || hinge.axis.norm() < 1e-9)
    throw RigError("jaw hinge needs a finite pivot and a non-zero axis");
  hinge_.pivot_mm = hinge.pivot_mm;
  hinge_.axis = hinge.axis.normalized();
}

JawHingeFit Rig::fitJaw(const std::vector<Eigen::Vector3d>& jaw_path_mm) {
  JawHingeFit fit = fitJawHinge(jaw_path_mm, description_.jaw.min_arc_deg);
  if (fit.ok) setJawHinge(fit.hinge);
  return fit;
}

RigFrame Rig::makeFrame() const {
  RigFrame f;
  f.tongue_pos_mm = tongue_.positions_mm;
  f.tongue_normals = tongue_.normals;
  f.bones = chain_.rest();
  f.control_points_mm = rest_points_;
  return f;
}

void Rig::evaluate(const std::map<std::string, Eigen::Vector3d>& coils_mm, RigFrame& out) {
  for (std::size_t s = 0; s < sensors_.size(); ++s) {
    auto it = coils_mm.find(sensors_[s]);
    scratch_mm_.col(s) = it != coils_mm.end()
                             ? it->second
                             : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  evaluate(scratch_mm_, out);
}

void Rig::evaluate(const Eigen::Matrix3Xd& coils_mm, RigFrame& out) {
  // A frame not made by makeFrame() (or by another rig) is re-sized: allocates once.
  if (out.tongue_pos_mm.cols() != tongue_.vertexCount() ||
      out.tongue_normals.cols() != tongue_.vertexCount() ||
      static_cast<int>(out.bones.size()) != chain_.boneCount() ||
      out.control_points_mm.cols() != rest_points_.cols())
    out = makeFrame();
  const Eigen::Index slots = std::min<Eigen::Index>(coils_mm.cols(), last_mm_.cols());
  for (Eigen::Index s = 0; s < slots; ++s)
    if (coils_mm.col(s).allFinite()) last_mm_.col(s) = coils_mm.col(s);
  const Eigen::Matrix3Xd& c = bound_ ? last_mm_ : bind_mm_;

  out.jaw_angle_rad = 0.0;
  out.T_head_mandible = Eigen::Isometry3d::Identity();
  if (jaw_slot_ >= 0 && bound_) {
    out.jaw_angle_rad = hinge_.angleRad(bind_mm_.col(jaw_slot_), c.col(jaw_slot_));
    out.T_head_mandible = hinge_.transform(out.jaw_angle_rad);
  }
  const int n = static_cast<int>(rest_points_.cols());
  for (int i = 0; i < n; ++i)
    out.control_points_mm.col(i) =
        jaw_carried_[i] ? Eigen::Vector3d(out.T_head_mandible * rest_points_.col(i))
                        : Eigen::Vector3d(rest_points_.col(i));
  if (bound_) {
    for (std::size_t h = 0; h < description_.hooks.size(); ++h) {
      const HookDescription& hd = description_.hooks[h];
      const int slot = sensorIndex(hd.sensor);
      const Eigen::Vector3d delta = c.col(slot) - bind_mm_.col(slot);
      for (std::size_t k = 0; k < hd.points.size(); ++k)
        out.control_points_mm.col(hd.points[k]) += hook_factor_[h][k] * delta;
    }
  }
  for (int i = 0; i < n; ++i) curve_.setPosition(i, out.control_points_mm.col(i));
  polyline_.rebuild(curve_);
  chain_.solve(polyline_, out.bones.data());
  if (description_.skinning == SkinningMethod::Linear) {
    for (int b = 0; b < chain_.boneCount(); ++b)
      matrices_[b] = toSkinMatrix(skinTransform(chain_.rest()[b], out.bones[b]));
    lbs_.skin(matrices_.data(), out.tongue_pos_mm, out.tongue_normals);
  } else {
    dqs_.skin(chain_.rest().data(), out.bones.data(), out.tongue_pos_mm, out.tongue_normals);
  }
  // Pins before collision: the surface goes through the coils, then out of the palate and teeth.
  out.pin_max_correction_mm =
      bound_ && !pins_.empty() ? pins_.apply(c, out.tongue_pos_mm, out.tongue_normals).max_correction_mm : 0.0f;
  const CollisionStats cs =
      collide_ ? collider_.apply(out.T_head_mandible, out.tongue_pos_mm, out.tongue_normals)
               : CollisionStats{};
  out.collision_pushed_vertices = cs.pushed_vertices;
  out.collision_moved_vertices = cs.moved_vertices;
  out.collision_max_penetration_mm = cs.max_penetration_mm;
}

}  // namespace emalive::core::rig
