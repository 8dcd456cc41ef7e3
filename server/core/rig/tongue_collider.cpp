#include "server/core/rig/tongue_collider.hpp"

#include "server/core/rig/rig_error.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace emalive::core::rig {

namespace {
// CSR lists from (vertex, item) pairs.
void buildCsr(int n, std::vector<std::pair<int, int>>& pairs, std::vector<int>& start,
              std::vector<int>& items) {
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  start.assign(n + 1, 0);
  for (const auto& pr : pairs) ++start[pr.first + 1];
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  items.resize(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) items[i] = pairs[i].second;
}
}  // namespace

TongueCollider::TongueCollider(const TriMesh& tongue, SignedDistanceField head_field,
                               SignedDistanceField mandible_field,
                               const CollisionSettings& settings)
    : head_(std::move(head_field)),
      mandible_(std::move(mandible_field)),
      settings_(settings),
      vertex_count_(tongue.vertexCount()),
      triangles_(tongue.triangles) {
  if (!(settings_.margin_mm >= 0) || !(settings_.falloff_mm >= 0) || settings_.rings < 0 ||
      !(settings_.ring_decay >= 0 && settings_.ring_decay < 1))
    throw RigError("collision: margin and falloff must be >= 0, rings >= 0, decay in [0, 1)");
  const int n = vertex_count_;
  std::vector<std::pair<int, int>> rings, faces;
  for (int t = 0; t < triangles_.cols(); ++t)
    for (int e = 0; e < 3; ++e) {
      const int a = triangles_(e, t), b = triangles_((e + 1) % 3, t);
      rings.push_back({a, b});
      rings.push_back({b, a});
      faces.push_back({a, t});
    }
  buildCsr(n, rings, ring_start_, ring_);
  buildCsr(n, faces, face_start_, face_);
  push_.assign(n, 0.0f);
  disp_.assign(n, Eigen::Vector3f::Zero());
  own_disp_.assign(n, Eigen::Vector3f::Zero());
  target_.assign(n, 0.0f);
  own_.assign(n, 0);
  mark_.assign(n, 0);
  margin_.assign(n, static_cast<float>(settings_.margin_mm));
  falloff_.assign(n, static_cast<float>(settings_.falloff_mm));
  if (settings_.keep_rest_contact) {
    // Per vertex, from its rest distance d0 (the mandible at its rest place, T = identity):
    //  - d0 ≥ margin + falloff: unchanged;
    //  - 0 ≤ d0 < margin + falloff: margin min(margin, d0 / 2), falloff d0 − that margin, so the
    //    push starts only when the vertex comes closer than at rest and never lets it in;
    //  - d0 < 0 (inside at rest): margin d0, hard clamp: never deeper than at rest.
    const Eigen::Matrix3f I = Eigen::Matrix3f::Identity();
    const float m = static_cast<float>(settings_.margin_mm), w = static_cast<float>(settings_.falloff_mm);
    for (int v = 0; v < n; ++v) {
      float d0;
      Eigen::Vector3f dir;
      if (!lookup(tongue.positions_mm.col(v), I, Eigen::Vector3f::Zero(), I, d0, dir) || d0 >= m + w) continue;
      if (d0 >= 0.0f) {
        margin_[v] = std::min(m, 0.5f * d0);
        falloff_[v] = std::min(w, d0 - margin_[v]);
      } else {
        margin_[v] = d0;
        falloff_[v] = 0.0f;
      }
    }
  }
  moved_.reserve(n);
  frontier_.reserve(n);
  next_.reserve(n);
  normal_set_.reserve(n);
  face_set_.reserve(triangles_.cols());
  face_mark_.assign(triangles_.cols(), 0);
  face_before_.assign(triangles_.cols(), Eigen::Vector3f::Zero());
  face_after_.assign(triangles_.cols(), Eigen::Vector3f::Zero());
}

void TongueCollider::reach(const Eigen::Vector3f& p, float target, int steps, const Eigen::Matrix3f& R_mh,
                           const Eigen::Vector3f& t_mh, const Eigen::Matrix3f& R_hm,
                           Eigen::Vector3f& disp) const {
  for (int step = 0; step < steps; ++step) {
    float d1;
    Eigen::Vector3f dir1;
    if (!lookup(p + disp, R_mh, t_mh, R_hm, d1, dir1) || d1 >= target - 0.02f) break;
    disp += (target - d1) * dir1;
  }
}

float TongueCollider::clampedPush(float d, float m, float w) const {
  if (d >= m + w) return 0.0f;
  if (w <= 0.0f || d <= m - w) return m - d;
  const float s = d - (m - w);
  return m + s * s / (4.0f * w) - d;
}

bool TongueCollider::lookup(const Eigen::Vector3f& p, const Eigen::Matrix3f& R_mh,
                            const Eigen::Vector3f& t_mh, const Eigen::Matrix3f& R_hm, float& d,
                            Eigen::Vector3f& dir) const {
  const float reach = static_cast<float>(settings_.margin_mm + settings_.falloff_mm);
  bool found = false;
  float dh;
  Eigen::Vector3f g;
  if (!head_.fartherThan(p, reach) && head_.sample(p, dh, g) && dh < reach) {
    d = dh, dir = g, found = true;
  }
  const Eigen::Vector3f q = R_mh * p + t_mh;
  if (!mandible_.fartherThan(q, reach) && mandible_.sample(q, dh, g) && dh < reach &&
      (!found || dh < d)) {
    d = dh, dir = R_hm * g, found = true;
  }
  if (!found) return false;
  const float len = dir.norm();
  if (!(len > 1e-6f)) return false;  // flat spot of the field (medial axis): no direction
  dir /= len;
  return true;
}

Eigen::Vector3f TongueCollider::faceNormal(int t, const Eigen::Matrix3Xf& pos, bool before) const {
  auto at = [&](int u) -> Eigen::Vector3f {
    Eigen::Vector3f p = pos.col(u);
    if (before && (mark_[u] & 1)) p -= disp_[u];
    return p;
  };
  const Eigen::Vector3f a = at(triangles_(0, t));
  return (at(triangles_(1, t)) - a).cross(at(triangles_(2, t)) - a);
}

CollisionStats TongueCollider::apply(const Eigen::Isometry3d& T_head_mandible,
                                     Eigen::Matrix3Xf& pos, Eigen::Matrix3Xf& normals) {
  CollisionStats stats;
  if (pos.cols() != vertex_count_ || normals.cols() != vertex_count_) return stats;
  const Eigen::Matrix3f R_hm = T_head_mandible.linear().cast<float>();
  const Eigen::Matrix3f R_mh = R_hm.transpose();
  const Eigen::Vector3f t_mh = -(R_mh * T_head_mandible.translation().cast<float>());

  // 1-2. Own contacts. The push goes along the gradient; where the field bends (corners, near
  // a medial axis) one step may fall short, so up to kSteps re-samples correct it towards the
  // same target distance d' = f(d₀).
  constexpr int kSteps = 4;
  frontier_.clear();
  for (int v = 0; v < vertex_count_; ++v) {
    float d;
    Eigen::Vector3f dir;
    if (!lookup(pos.col(v), R_mh, t_mh, R_hm, d, dir)) continue;
    const float a = clampedPush(d, margin_[v], falloff_[v]);
    if (!(a > 0.0f)) continue;
    stats.max_penetration_mm = std::max(stats.max_penetration_mm, std::min(0.0f, margin_[v]) - d);
    const float target = d + a;
    Eigen::Vector3f disp = a * dir;
    reach(pos.col(v), target, kSteps - 1, R_mh, t_mh, R_hm, disp);
    disp_[v] = disp, own_disp_[v] = disp, push_[v] = disp.norm(), own_[v] = push_[v] > 0.0f;
    target_[v] = target;
    frontier_.push_back(v);
  }
  stats.pushed_vertices = static_cast<int>(frontier_.size());
  if (frontier_.empty()) return stats;
  moved_ = frontier_;
  for (int v : moved_) mark_[v] = 1;

  // 3. Propagation, ring by ring.
  const float decay = static_cast<float>(settings_.ring_decay);
  for (int r = 0; r < settings_.rings && decay > 0.0f; ++r) {
    next_.clear();
    for (int v : frontier_) {
      if (decay * push_[v] <= 0.0f) continue;
      const Eigen::Vector3f carried = decay * disp_[v];
      for (int k = ring_start_[v]; k < ring_start_[v + 1]; ++k) {
        const int u = ring_[k];
        // Without a contact of its own, u would move by exactly decay × push_[v]: skip early.
        if (!own_[u] && decay * push_[v] <= push_[u]) continue;
        // u takes the pusher's displacement, scaled; a contact vertex plus the shortfall of its
        // own step-2 push along its own direction (the nearest displacement meeting both).
        // Scaling u's own displacement up instead moves it along a direction that can differ
        // much from its neighbour's (round a sheet's rim, over a ridge): the step between the
        // two then grows with the carried amount, beyond the hard projection's.
        Eigen::Vector3f next = carried;
        if (own_[u]) {
          const float own = own_disp_[u].norm();
          const Eigen::Vector3f dir = own_disp_[u] / own;
          next += std::max(0.0f, own - carried.dot(dir)) * dir;
        }
        const float amount = next.norm();
        if (amount <= push_[u]) continue;
        disp_[u] = next;
        push_[u] = amount;
        if (own_[u]) own_[u] = 2;
        if (!(mark_[u] & 1)) {
          mark_[u] |= 1;
          moved_.push_back(u);
        }
        // Whatever moved farther carries on in the next pass: also a contact vertex (already
        // moved in step 2) raised by its neighbour, else the vertices beyond it get only the
        // decay of its own, smaller push and the step moves out to them.
        if (!(mark_[u] & 4)) {
          mark_[u] |= 4;
          next_.push_back(u);
        }
      }
    }
    for (int u : next_) mark_[u] &= ~4;
    std::swap(frontier_, next_);
  }
  // A contact vertex that follows a neighbour meets its own push only to first order at its
  // skinned place; moved sideways it may meet another part of the surface (a tooth beside the
  // ridge): re-sampled where it goes, it is stepped on to its target distance like in step 2.
  for (int v : moved_)
    if (own_[v] == 2) reach(pos.col(v), target_[v], kSteps, R_mh, t_mh, R_hm, disp_[v]);
  for (int v : moved_) pos.col(v) += disp_[v];
  stats.moved_vertices = static_cast<int>(moved_.size());

  // 4. Normals of the moved vertices and their 1-ring.
  normal_set_.clear();
  for (int v : moved_)
    for (int k = ring_start_[v] - 1; k < ring_start_[v + 1]; ++k) {
      const int u = k < ring_start_[v] ? v : ring_[k];
      if (mark_[u] & 2) continue;
      mark_[u] |= 2;
      normal_set_.push_back(u);
    }
  // Each face of that set is evaluated once (before and after the move: the same product when
  // none of its corners moved), then summed per vertex in incidence order.
  face_set_.clear();
  for (int v : normal_set_)
    for (int f = face_start_[v]; f < face_start_[v + 1]; ++f) {
      const int t = face_[f];
      if (face_mark_[t]) continue;
      face_mark_[t] = 1;
      face_set_.push_back(t);
    }
  for (int t : face_set_) {
    face_after_[t] = faceNormal(t, pos, false);
    const bool moved = (mark_[triangles_(0, t)] | mark_[triangles_(1, t)] | mark_[triangles_(2, t)]) & 1;
    face_before_[t] = moved ? faceNormal(t, pos, true) : face_after_[t];
  }
  for (int v : normal_set_) {
    Eigen::Vector3f before = Eigen::Vector3f::Zero(), after = Eigen::Vector3f::Zero();
    for (int f = face_start_[v]; f < face_start_[v + 1]; ++f) {
      before += face_before_[face_[f]];
      after += face_after_[face_[f]];
    }
    const float lb = before.norm(), la = after.norm();
    Eigen::Vector3f n = normals.col(v);
    if (lb > 0.0f && la > 0.0f) n += after / la - before / lb;
    const float len = n.norm();
    if (len > 1e-12f) normals.col(v) = n / len;
  }

  // Reset the scratch over what was touched.
  for (int v : normal_set_) mark_[v] = 0;
  for (int t : face_set_) face_mark_[t] = 0;
  for (int v : moved_) push_[v] = 0.0f, disp_[v].setZero(), own_disp_[v].setZero(), own_[v] = 0, mark_[v] = 0;
  return stats;
}

}  // namespace emalive::core::rig
