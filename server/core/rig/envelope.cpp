#include "server/core/rig/envelope.hpp"

#include "server/core/rig/rig_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

namespace emalive::core::rig {

// Distance from v to the bone's envelope surface (negative inside) and the radius used.
static void envelopeDistance(const Eigen::Vector3d& v, const Eigen::Vector3d& head,
                             const Eigen::Vector3d& tail, double rh, double rt, double& dist,
                             double& rad) {
  Eigen::Vector3d axis = tail - head;
  const double l = axis.norm();
  if (l > 0.0) axis /= l;
  const Eigen::Vector3d p = v - head;
  const double a = axis.dot(p);
  if (a < 0.0) {
    dist = p.norm();
    rad = rh;
  } else if (a > l) {
    dist = (v - tail).norm();
    rad = rt;
  } else {
    dist = std::sqrt(std::max(p.squaredNorm() - a * a, 0.0));
    rad = l > 0.0 ? (a / l) * rt + (1.0 - a / l) * rh : rh;
  }
}

double envelopeFactor(const Eigen::Vector3d& v, const Eigen::Vector3d& head,
                      const Eigen::Vector3d& tail, double radius_head, double radius_tail,
                      double falloff) {
  double d = 0.0, r = 0.0;
  envelopeDistance(v, head, tail, radius_head, radius_tail, d, r);
  if (d < r) return 1.0;
  if (falloff == 0.0 || d >= r + falloff) return 0.0;
  const double e = d - r;
  return 1.0 - (e * e) / (falloff * falloff);
}

SkinWeights bakeEnvelopeWeights(const Eigen::Matrix3Xf& positions,
                                const std::vector<BonePose>& rest_bones,
                                const std::vector<BoneEnvelope>& envelopes,
                                int max_influences) {
  if (envelopes.size() != rest_bones.size())
    throw RigError("envelope count " + std::to_string(envelopes.size()) + " != bone count " +
                   std::to_string(rest_bones.size()));
  max_influences = std::clamp(max_influences, 1, kMaxInfluences);
  const int n = static_cast<int>(positions.cols());
  SkinWeights w;
  w.bones.setZero(kMaxInfluences, n);
  w.weights.setZero(kMaxInfluences, n);
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d p = positions.col(v).cast<double>();
    // (factor, −distance, bone): a higher factor wins; among equal factors (all 1 inside their
    // radii) the nearer bone. One slot more than kept: the strongest dropped factor.
    std::array<std::tuple<double, double, int>, kMaxInfluences + 1> top{};
    const int slots = max_influences + 1;
    int count = 0;
    double nearest_gap = std::numeric_limits<double>::infinity();
    for (int b = 0; b < static_cast<int>(rest_bones.size()); ++b) {
      const BoneEnvelope& e = envelopes[b];
      const double f = envelopeFactor(p, rest_bones[b].head, rest_bones[b].tail, e.radius_head_mm,
                                      e.radius_tail_mm, e.falloff_mm) *
                       e.weight;
      double d = 0.0, r = 0.0;
      envelopeDistance(p, rest_bones[b].head, rest_bones[b].tail, e.radius_head_mm,
                       e.radius_tail_mm, d, r);
      if (!(f > 0.0)) {
        nearest_gap = std::min(nearest_gap, d - r - e.falloff_mm);
        continue;
      }
      const std::tuple<double, double, int> cand{f, -d, b};
      auto better = [](const auto& x, const auto& y) {
        return std::get<0>(x) > std::get<0>(y) ||
               (std::get<0>(x) == std::get<0>(y) && std::get<1>(x) > std::get<1>(y));
      };
      // Insert into the descending top list.
      if (count < slots) {
        top[count++] = cand;
      } else if (better(cand, top[count - 1])) {
        top[count - 1] = cand;
      } else {
        continue;
      }
      for (int k = count - 1; k > 0 && better(top[k], top[k - 1]); --k) std::swap(top[k], top[k - 1]);
    }
    if (count == 0) {
      std::ostringstream m;
      m << "tongue vertex " << v << " at (" << p.x() << ", " << p.y() << ", " << p.z()
        << ") mm lies outside every bone envelope (nearest envelope shell " << nearest_gap
        << " mm away): enlarge the envelope radii or falloff";
      throw RigError(m.str());
    }
    // Keep the strongest max_influences, each less the strongest dropped one: where the kept set
    // changes across the mesh the outgoing bone's weight has reached 0, so the weights (and the
    // skinned surface) stay continuous instead of stepping.
    const int kept = std::min(count, max_influences);
    const double dropped = count > max_influences ? std::get<0>(top[max_influences]) : 0.0;
    double sum = 0.0;
    for (int k = 0; k < kept; ++k) sum += std::get<0>(top[k]) - dropped;
    for (int k = 0; k < kMaxInfluences; ++k) {
      w.bones(k, v) = std::get<2>(top[k < kept ? k : 0]);
      w.weights(k, v) =
          k < kept ? static_cast<float>((std::get<0>(top[k]) - dropped) / sum) : 0.0f;
    }
    if (!(sum > 0.0)) {  // more than max_influences bones tie: share equally among the kept
      for (int k = 0; k < kMaxInfluences; ++k) w.weights(k, v) = k < kept ? 1.0f / kept : 0.0f;
    }
  }
  return w;
}

}  // namespace emalive::core::rig
