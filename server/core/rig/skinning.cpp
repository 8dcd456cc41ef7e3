#include "server/core/rig/skinning.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>

namespace emalive::core::rig {

Eigen::Matrix<double, 3, 4> skinTransform(const BonePose& rest, const BonePose& pose) {
  const Eigen::Matrix3d lin =
      pose.rotation * pose.scale.asDiagonal() * rest.rotation.transpose();
  Eigen::Matrix<double, 3, 4> t;
  t.leftCols<3>() = lin;
  t.col(3) = pose.head - lin * rest.head;
  return t;
}

SkinMatrix toSkinMatrix(const Eigen::Matrix<double, 3, 4>& t) {
  SkinMatrix s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s.m[r * 4 + c] = static_cast<float>(t(r, c));
  return s;
}

LinearBlendSkinner::LinearBlendSkinner(const Eigen::Matrix3Xf& rest_positions,
                                       const Eigen::Matrix3Xf& rest_normals,
                                       const SkinWeights& weights, int bone_count) {
  const int n = static_cast<int>(rest_positions.cols());
  has_normals_ = rest_normals.cols() == n && n > 0;
  // Canonical bone set per vertex: used slots sorted by bone, unused slots repeat the smallest.
  std::map<std::array<int, kMaxInfluences>, std::vector<std::pair<int, std::array<float, kMaxInfluences>>>>
      groups;
  for (int v = 0; v < n; ++v) {
    std::array<std::pair<int, float>, kMaxInfluences> slots;
    int used = 0;
    for (int k = 0; k < kMaxInfluences; ++k)
      if (weights.weights(k, v) > 0.0f)
        slots[used++] = {std::clamp(weights.bones(k, v), 0, bone_count - 1), weights.weights(k, v)};
    if (used == 0) slots[used++] = {std::clamp(weights.bones(0, v), 0, bone_count - 1), 1.0f};
    // Insertion sort of at most kMaxInfluences slots (std::sort's inlined threshold of 16 makes
    // gcc 12 at -O2 warn about this 4-element array).
    for (int i = 1; i < used; ++i)
      for (int j = i; j > 0 && slots[j] < slots[j - 1]; --j) std::swap(slots[j], slots[j - 1]);
    std::array<int, kMaxInfluences> key;
    std::array<float, kMaxInfluences> w;
    for (int k = 0; k < kMaxInfluences; ++k) {
      key[k] = k < used ? slots[k].first : slots[0].first;
      w[k] = k < used ? slots[k].second : 0.0f;
    }
    groups[key].push_back({v, w});
  }
  order_.reserve(n);
  for (auto& c : p_) c.resize(n);
  for (auto& c : out_p_) c.resize(n);
  if (has_normals_) {
    for (auto& c : n_) c.resize(n);
    for (auto& c : out_n_) c.resize(n);
  }
  for (auto& c : w_) c.resize(n);
  for (const auto& [key, members] : groups) {
    Cluster cl{key, static_cast<int>(order_.size()), 0};
    for (const auto& [v, w] : members) {
      const int slot = static_cast<int>(order_.size());
      order_.push_back(v);
      for (int a = 0; a < 3; ++a) {
        p_[a][slot] = rest_positions(a, v);
        if (has_normals_) n_[a][slot] = rest_normals(a, v);
      }
      for (int k = 0; k < kMaxInfluences; ++k) w_[k][slot] = w[k];
    }
    cl.end = static_cast<int>(order_.size());
    clusters_.push_back(cl);
  }
}

namespace {

// The blend kernel over one cluster: a, b, c, d are the cluster's four bone matrices.
template <bool kNormals>
inline __attribute__((always_inline)) void blendCluster(const float* __restrict a, const float* __restrict b, const float* __restrict c,
                  const float* __restrict d, int begin, int end, const float* __restrict w0,
                  const float* __restrict w1, const float* __restrict w2,
                  const float* __restrict w3, const float* __restrict px,
                  const float* __restrict py, const float* __restrict pz,
                  const float* __restrict nx, const float* __restrict ny,
                  const float* __restrict nz, float* __restrict ox, float* __restrict oy,
                  float* __restrict oz, float* __restrict onx, float* __restrict ony,
                  float* __restrict onz) {
  float ma[12], mb[12], mc[12], md[12];
  for (int k = 0; k < 12; ++k) ma[k] = a[k], mb[k] = b[k], mc[k] = c[k], md[k] = d[k];
  for (int i = begin; i < end; ++i) {
    float m[12];
    for (int k = 0; k < 12; ++k) m[k] = w0[i] * ma[k] + w1[i] * mb[k] + w2[i] * mc[k] + w3[i] * md[k];
    const float x = px[i], y = py[i], z = pz[i];
    ox[i] = m[0] * x + m[1] * y + m[2] * z + m[3];
    oy[i] = m[4] * x + m[5] * y + m[6] * z + m[7];
    oz[i] = m[8] * x + m[9] * y + m[10] * z + m[11];
    if constexpr (kNormals) {
      // Columns a0 = (m0 m4 m8), a1 = (m1 m5 m9), a2 = (m2 m6 m10); cof = [a1×a2, a2×a0, a0×a1].
      const float c0x = m[5] * m[10] - m[9] * m[6], c0y = m[9] * m[2] - m[1] * m[10],
                  c0z = m[1] * m[6] - m[5] * m[2];
      const float c1x = m[6] * m[8] - m[10] * m[4], c1y = m[10] * m[0] - m[2] * m[8],
                  c1z = m[2] * m[4] - m[6] * m[0];
      const float c2x = m[4] * m[9] - m[8] * m[5], c2y = m[8] * m[1] - m[0] * m[9],
                  c2z = m[0] * m[5] - m[4] * m[1];
      const float u = nx[i], v = ny[i], s = nz[i];
      const float rx = c0x * u + c1x * v + c2x * s;
      const float ry = c0y * u + c1y * v + c2y * s;
      const float rz = c0z * u + c1z * v + c2z * s;
      const float inv = 1.0f / std::sqrt(rx * rx + ry * ry + rz * rz + 1e-30f);
      onx[i] = rx * inv;
      ony[i] = ry * inv;
      onz[i] = rz * inv;
    }
  }
}

using BlendFn = void (*)(const float*, const float*, const float*, const float*, int, int,
                        const float*, const float*, const float*, const float*, const float*,
                        const float*, const float*, const float*, const float*, const float*,
                        float*, float*, float*, float*, float*, float*);

// The kernel compiled for AVX2 + FMA as well (8 floats per vector), chosen at run time when the
// CPU has them; the default build targets baseline x86-64 (SSE2, 4 floats).
#if defined(__GNUC__) && defined(__x86_64__)
#define EMALIVE_HAVE_AVX2_KERNEL 1
template <bool kNormals>
__attribute__((target("avx2,fma"))) void blendClusterAvx2(
    const float* __restrict a, const float* __restrict b, const float* __restrict c,
    const float* __restrict d, int begin, int end, const float* __restrict w0,
    const float* __restrict w1, const float* __restrict w2, const float* __restrict w3,
    const float* __restrict px, const float* __restrict py, const float* __restrict pz,
    const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
    float* __restrict ox, float* __restrict oy, float* __restrict oz, float* __restrict onx,
    float* __restrict ony, float* __restrict onz) {
  // The same kernel, inlined here and so compiled for this function's target.
  blendCluster<kNormals>(a, b, c, d, begin, end, w0, w1, w2, w3, px, py, pz, nx, ny, nz, ox, oy,
                         oz, onx, ony, onz);
}
#endif

template <bool kNormals>
BlendFn pickKernel() {
#ifdef EMALIVE_HAVE_AVX2_KERNEL
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return &blendClusterAvx2<kNormals>;
#endif
  return &blendCluster<kNormals>;
}

}  // namespace

void LinearBlendSkinner::skin(const SkinMatrix* matrices, Eigen::Matrix3Xf& positions,
                              Eigen::Matrix3Xf& normals) {
  static const BlendFn kWithNormals = pickKernel<true>();
  static const BlendFn kPositions = pickKernel<false>();
  for (const Cluster& cl : clusters_) {
    const float* a = matrices[cl.bones[0]].m.data();
    const float* b = matrices[cl.bones[1]].m.data();
    const float* c = matrices[cl.bones[2]].m.data();
    const float* d = matrices[cl.bones[3]].m.data();
    if (has_normals_)
      kWithNormals(a, b, c, d, cl.begin, cl.end, w_[0].data(), w_[1].data(), w_[2].data(),
                         w_[3].data(), p_[0].data(), p_[1].data(), p_[2].data(), n_[0].data(),
                         n_[1].data(), n_[2].data(), out_p_[0].data(), out_p_[1].data(),
                         out_p_[2].data(), out_n_[0].data(), out_n_[1].data(), out_n_[2].data());
    else
      kPositions(a, b, c, d, cl.begin, cl.end, w_[0].data(), w_[1].data(), w_[2].data(),
                          w_[3].data(), p_[0].data(), p_[1].data(), p_[2].data(), nullptr, nullptr,
                          nullptr, out_p_[0].data(), out_p_[1].data(), out_p_[2].data(), nullptr,
                          nullptr, nullptr);
  }
  // Back to the caller's vertex order (3 × n column-major, i.e. interleaved xyz).
  const int n = vertexCount();
  float* __restrict pos = positions.data();
  for (int i = 0; i < n; ++i) {
    float* dst = pos + 3 * order_[i];
    dst[0] = out_p_[0][i], dst[1] = out_p_[1][i], dst[2] = out_p_[2][i];
  }
  if (has_normals_) {
    float* __restrict nor = normals.data();
    for (int i = 0; i < n; ++i) {
      float* dst = nor + 3 * order_[i];
      dst[0] = out_n_[0][i], dst[1] = out_n_[1][i], dst[2] = out_n_[2][i];
    }
  }
}

void skinLinearNaive(const Eigen::Matrix3Xf& rest_positions, const Eigen::Matrix3Xf& rest_normals,
                     const SkinWeights& weights, const SkinMatrix* matrices,
                     Eigen::Matrix3Xf& positions, Eigen::Matrix3Xf& normals) {
  const int n = static_cast<int>(rest_positions.cols());
  const bool with_normals = rest_normals.cols() == n;
  for (int v = 0; v < n; ++v) {
    Eigen::Matrix<float, 3, 4> m = Eigen::Matrix<float, 3, 4>::Zero();
    for (int k = 0; k < kMaxInfluences; ++k) {
      const float w = weights.weights(k, v);
      if (w == 0.0f) continue;
      const SkinMatrix& s = matrices[weights.bones(k, v)];
      m += w * Eigen::Map<const Eigen::Matrix<float, 3, 4, Eigen::RowMajor>>(s.m.data());
    }
    positions.col(v) = m.leftCols<3>() * rest_positions.col(v) + m.col(3);
    if (with_normals) {
      const Eigen::Matrix3f a = m.leftCols<3>();
      Eigen::Matrix3f cof;
      cof.col(0) = a.col(1).cross(a.col(2));
      cof.col(1) = a.col(2).cross(a.col(0));
      cof.col(2) = a.col(0).cross(a.col(1));
      normals.col(v) = (cof * rest_normals.col(v)).normalized();
    }
  }
}

namespace {
Eigen::Vector4d quatMul(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
}  // namespace

DualQuaternionSkinner::DualQuaternionSkinner(Eigen::Matrix3Xf rest_positions,
                                             Eigen::Matrix3Xf rest_normals, SkinWeights weights,
                                             int bone_count)
    : rest_p_(std::move(rest_positions)),
      rest_n_(std::move(rest_normals)),
      weights_(std::move(weights)),
      dq_(bone_count) {}

void DualQuaternionSkinner::skin(const BonePose* rest, const BonePose* pose,
                                 Eigen::Matrix3Xf& positions, Eigen::Matrix3Xf& normals) {
  // Per bone: M = Rigid · S with S = scale about the rest head in the rest bone frame and
  // Rigid = rotation R_pose R_rest^T taking the rest head to the posed head.
  for (std::size_t b = 0; b < dq_.size(); ++b) {
    const Eigen::Matrix3d sl = rest[b].rotation * pose[b].scale.asDiagonal() *
                               rest[b].rotation.transpose();
    dq_[b].scale.leftCols<3>() = sl;
    dq_[b].scale.col(3) = rest[b].head - sl * rest[b].head;
    const Eigen::Matrix3d r = pose[b].rotation * rest[b].rotation.transpose();
    const Eigen::Vector3d t = pose[b].head - r * rest[b].head;
    const Eigen::Quaterniond q(r);
    dq_[b].real = {q.w(), q.x(), q.y(), q.z()};
    dq_[b].dual = 0.5 * quatMul(Eigen::Vector4d(0.0, t.x(), t.y(), t.z()), dq_[b].real);
  }
  const int n = static_cast<int>(rest_p_.cols());
  const bool with_normals = rest_n_.cols() == n;
  for (int v = 0; v < n; ++v) {
    Eigen::Matrix<double, 3, 4> s = Eigen::Matrix<double, 3, 4>::Zero();
    Eigen::Vector4d real = Eigen::Vector4d::Zero(), dual = Eigen::Vector4d::Zero();
    const Eigen::Vector4d& pivot = dq_[weights_.bones(0, v)].real;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const double w = weights_.weights(k, v);
      if (w == 0.0) continue;
      const BoneDq& d = dq_[weights_.bones(k, v)];
      s += w * d.scale;
      const double sign = d.real.dot(pivot) < 0.0 ? -1.0 : 1.0;  // shortest path
      real += sign * w * d.real;
      dual += sign * w * d.dual;
    }
    const double len = real.norm();
    real /= len;
    dual /= len;
    const Eigen::Quaterniond q(real[0], real[1], real[2], real[3]);
    const Eigen::Vector4d conj(real[0], -real[1], -real[2], -real[3]);
    const Eigen::Vector3d t = 2.0 * quatMul(dual, conj).tail<3>();
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Eigen::Vector3d p = s.leftCols<3>() * rest_p_.col(v).cast<double>() + s.col(3);
    positions.col(v) = (r * p + t).cast<float>();
    if (with_normals) {
      const Eigen::Matrix3d a = s.leftCols<3>();
      Eigen::Matrix3d cof;
      cof.col(0) = a.col(1).cross(a.col(2));
      cof.col(1) = a.col(2).cross(a.col(0));
      cof.col(2) = a.col(0).cross(a.col(1));
      normals.col(v) = (r * (cof * rest_n_.col(v).cast<double>())).normalized().cast<float>();
    }
  }
}

}  // namespace emalive::core::rig
