#include "server/core/rig/rig_description.hpp"

#include "server/core/rig/nurbs_curve.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core::rig {

static std::string idx(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

std::string RigDescription::validate() const {
  const int n = static_cast<int>(curve.points_mm.size());
  Eigen::Matrix3Xd p(3, n);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) p.col(i) = curve.points_mm[i];
  if (!curve.weights.empty()) {
    if (static_cast<int>(curve.weights.size()) != n)
      return "curve.points: " + std::to_string(n) + " points but " +
             std::to_string(curve.weights.size()) + " weights";
    for (int i = 0; i < n; ++i) w[i] = curve.weights[i];
  }
  if (std::string m = NurbsCurve::validate(curve.order, p, w); !m.empty()) return "curve: " + m;
  if (curve.resolution < 1 || curve.resolution > 1024)
    return "curve.resolution: " + std::to_string(curve.resolution) + " outside 1..1024";
  for (std::size_t i = 0; i < curve.jaw_carried.size(); ++i)
    if (curve.jaw_carried[i] < 0 || curve.jaw_carried[i] >= n)
      return idx("curve.jaw_carried", i) + ": index " + std::to_string(curve.jaw_carried[i]) +
             " outside 0.." + std::to_string(n - 1);
  if (hooks.empty()) return "hooks: at least one hook is needed";
  for (std::size_t h = 0; h < hooks.size(); ++h) {
    const HookDescription& k = hooks[h];
    const std::string at = idx("hooks", h);
    if (k.sensor.empty()) return at + ".sensor: empty sensor name";
    if (k.points.empty()) return at + ".points: no control points";
    for (std::size_t i = 0; i < k.points.size(); ++i)
      if (k.points[i] < 0 || k.points[i] >= n)
        return idx(at + ".points", i) + ": index " + std::to_string(k.points[i]) +
               " outside 0.." + std::to_string(n - 1);
    if (!std::isfinite(k.strength)) return at + ".strength: not finite";
    if (k.falloff != FalloffShape::None && !(k.radius_mm > 0.0))
      return at + ".radius_mm: must be > 0 for falloff '" +
             std::string(falloffShapeName(k.falloff)) + "'";
  }
  if (chain.bone_count < 1 || chain.bone_count > 256)
    return "chain.bones: " + std::to_string(chain.bone_count) + " outside 1..256";
  if (!(chain.bulge >= 0.0) || !std::isfinite(chain.bulge)) return "chain.bulge: must be >= 0";
  auto checkEnvelope = [](const std::string& at, const BoneEnvelope& e) -> std::string {
    if (!(e.radius_head_mm >= 0.0) || !std::isfinite(e.radius_head_mm))
      return at + ".radius_head_mm: must be >= 0";
    if (!(e.radius_tail_mm >= 0.0) || !std::isfinite(e.radius_tail_mm))
      return at + ".radius_tail_mm: must be >= 0";
    if (!(e.falloff_mm >= 0.0) || !std::isfinite(e.falloff_mm))
      return at + ".falloff_mm: must be >= 0";
    if (!(e.weight >= 0.0) || !std::isfinite(e.weight)) return at + ".weight: must be >= 0";
    return {};
  };
  if (std::string m = checkEnvelope("envelope", {envelope.radius_head_mm, envelope.radius_tail_mm,
                                                 envelope.falloff_mm, 1.0});
      !m.empty())
    return m;
  if (!envelope.per_bone.empty() &&
      static_cast<int>(envelope.per_bone.size()) != chain.bone_count)
    return "envelope.per_bone: " + std::to_string(envelope.per_bone.size()) +
           " entries for " + std::to_string(chain.bone_count) + " bones";
  for (std::size_t b = 0; b < envelope.per_bone.size(); ++b)
    if (std::string m = checkEnvelope(idx("envelope.per_bone", b), envelope.per_bone[b]);
        !m.empty())
      return m;
  if (envelope.max_influences < 1 || envelope.max_influences > kMaxInfluences)
    return "envelope.max_influences: " + std::to_string(envelope.max_influences) +
           " outside 1.." + std::to_string(kMaxInfluences);
  if (!jaw.sensor.empty()) {
    if (!jaw.pivot_mm.allFinite()) return "jaw.pivot_mm: not finite";
    if (!jaw.axis.allFinite() || jaw.axis.norm() < 1e-9) return "jaw.axis: must be a non-zero vector";
  }
  if (!lateral.allFinite() || lateral.norm() < 1e-9) return "lateral: must be a non-zero vector";
  if (collision.enabled) {
    const CollisionDescription& c = collision;
    if (!(c.margin_mm >= 0.0) || !std::isfinite(c.margin_mm)) return "collision.margin_mm: must be >= 0";
    if (!(c.falloff_mm >= 0.0) || !std::isfinite(c.falloff_mm)) return "collision.falloff_mm: must be >= 0";
    if (c.rings < 0 || c.rings > 16) return "collision.rings: " + std::to_string(c.rings) + " outside 0..16";
    if (!(c.ring_decay >= 0.0 && c.ring_decay < 1.0)) return "collision.ring_decay: must be in [0, 1)";
    if (!(c.voxel_mm >= 0.1 && c.voxel_mm <= 10.0)) return "collision.voxel_mm: must be in 0.1..10";
    if (!(c.reach_mm > 0.0) || !std::isfinite(c.reach_mm)) return "collision.reach_mm: must be > 0";
    if (!c.maxilla && !c.mandible) return "collision.meshes: name maxilla and/or mandible";
  }
  if (pins.enabled) {
    if (!(pins.radius_mm > 0.0 && pins.radius_mm <= 200.0)) return "pins.radius_mm: must be in (0, 200]";
    if (!(pins.snap_mm >= 0.0 && pins.snap_mm <= 50.0)) return "pins.snap_mm: must be in [0, 50]";
    for (std::size_t i = 0; i < pins.sensors.size(); ++i) {
      const std::string& name = pins.sensors[i];
      const bool hooked = std::any_of(hooks.begin(), hooks.end(), [&](const HookDescription& h) { return h.sensor == name; });
      if (!hooked) return idx("pins.sensors", i) + ": \"" + name + "\" is not a hook sensor";
      for (std::size_t k = 0; k < i; ++k)
        if (pins.sensors[k] == name) return idx("pins.sensors", i) + ": \"" + name + "\" listed twice";
    }
  }
  for (std::size_t i = 0; i < bind_pose_mm.size(); ++i)
    if (!bind_pose_mm[i].second.allFinite())
      return "bind_pose." + bind_pose_mm[i].first + ": not finite";
  return {};
}

}  // namespace emalive::core::rig
