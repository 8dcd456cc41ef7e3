#pragma once
// Skinning of the tongue mesh by the posed bones.
// - Bone skin matrices M_b = pose_b · rest_b⁻¹ as 3×4 row-major floats.
// - LinearBlendSkinner: v' = Σ w_k M_bk v (weights sum to 1), normals by the cofactor of the
//   blended 3×3 (the inverse transpose up to scale), renormalised. For speed the vertices are
//   grouped at construction into clusters sharing the same bone set; inside a cluster the four
//   matrices are loop constants and the per-vertex data is structure-of-arrays, so the blend
//   vectorises (no gathers); on x86-64 CPUs with AVX2 + FMA an 8-wide build of the same kernel is
//   picked at run time. Output in the original vertex order.
// - skinLinearNaive: the straightforward per-vertex gather of four matrices; the reference.
// - DualQuaternionSkinner: Kavan's DQS with scale: the bones' rest-frame scale parts are blended
//   linearly first, then the rigid parts as dual quaternions (no candy-wrapper volume loss).
#include "server/core/rig/envelope.hpp"
#include "server/core/rig/spline_ik.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace emalive::core::rig {

// Row-major 3×4 affine matrix: x' = m[0] x + m[1] y + m[2] z + m[3], and so on.
struct SkinMatrix {
  std::array<float, 12> m;
};

// pose · rest⁻¹ of one bone (rotation, per-axis scale in the bone frame, head translation).
Eigen::Matrix<double, 3, 4> skinTransform(const BonePose& rest, const BonePose& pose);
SkinMatrix toSkinMatrix(const Eigen::Matrix<double, 3, 4>& t);

class LinearBlendSkinner {
 public:
  LinearBlendSkinner() = default;
  // rest_normals may be empty (then only positions are skinned). Bone indices in weights must
  // be < bone_count.
  LinearBlendSkinner(const Eigen::Matrix3Xf& rest_positions, const Eigen::Matrix3Xf& rest_normals,
                     const SkinWeights& weights, int bone_count);

  int vertexCount() const { return static_cast<int>(order_.size()); }
  int clusterCount() const { return static_cast<int>(clusters_.size()); }
  // matrices: one per bone. positions/normals must be 3 × vertexCount() (normals ignored when
  // the skinner has none). Allocation-free.
  void skin(const SkinMatrix* matrices, Eigen::Matrix3Xf& positions,
            Eigen::Matrix3Xf& normals);

 private:
  struct Cluster {
    std::array<int, kMaxInfluences> bones;
    int begin;
    int end;
  };
  bool has_normals_ = false;
  std::vector<Cluster> clusters_;
  std::vector<int> order_;  // cluster-ordered slot → original vertex index
  // Structure of arrays in cluster order: rest position, rest normal, weights; then output.
  std::array<std::vector<float>, 3> p_, n_, out_p_, out_n_;
  std::array<std::vector<float>, kMaxInfluences> w_;
};

// Reference LBS: gathers each vertex's matrices (same maths as LinearBlendSkinner).
void skinLinearNaive(const Eigen::Matrix3Xf& rest_positions, const Eigen::Matrix3Xf& rest_normals,
                     const SkinWeights& weights, const SkinMatrix* matrices,
                     Eigen::Matrix3Xf& positions, Eigen::Matrix3Xf& normals);

class DualQuaternionSkinner {
 public:
  DualQuaternionSkinner() = default;
  DualQuaternionSkinner(Eigen::Matrix3Xf rest_positions, Eigen::Matrix3Xf rest_normals,
                        SkinWeights weights, int bone_count);
  // rest/pose: the bones (boneCount entries each). Allocation-free.
  void skin(const BonePose* rest, const BonePose* pose, Eigen::Matrix3Xf& positions,
            Eigen::Matrix3Xf& normals);

 private:
  struct BoneDq {
    Eigen::Vector4d real;  // quaternion (w, x, y, z)
    Eigen::Vector4d dual;
    Eigen::Matrix<double, 3, 4> scale;  // rest-frame scale part S_b
  };
  Eigen::Matrix3Xf rest_p_, rest_n_;
  SkinWeights weights_;
  std::vector<BoneDq> dq_;
};

}  // namespace emalive::core::rig
