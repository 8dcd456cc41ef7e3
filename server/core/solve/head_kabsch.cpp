#include "server/core/solve/head_kabsch.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace emalive::core {

KabschResult weightedKabsch(const KabschInput& in) {
  KabschResult res;
  const std::size_t n = in.from_pts.size();
  double wsum = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    wsum += in.pt_weights[i];
    ca += in.pt_weights[i] * in.from_pts[i];
    cb += in.pt_weights[i] * in.to_pts[i];
  }
  if (!(wsum > 0)) return res;  // the translation needs at least one point
  ca /= wsum;
  cb /= wsum;
  // Cross-covariance: points about their centroids plus the direction pairs.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i)
    H += in.pt_weights[i] * (in.from_pts[i] - ca) * (in.to_pts[i] - cb).transpose();
  for (std::size_t j = 0; j < in.from_dirs.size(); ++j)
    H += in.dir_weights[j] * in.from_dirs[j] * in.to_dirs[j].transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  // Rank 2 suffices (the third axis follows from orthonormality); rank 1 leaves a free rotation.
  if (!(s[0] > 0) || s[1] <= 1e-9 * s[0]) return res;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  res.T_to_from.linear() = R;
  res.T_to_from.translation() = cb - R * ca;
  double e2 = 0;
  for (std::size_t i = 0; i < n; ++i)
    e2 += in.pt_weights[i] * (R * in.from_pts[i] + res.T_to_from.translation() - in.to_pts[i]).squaredNorm();
  res.rms_mm = std::sqrt(e2 / wsum);
  res.ok = true;
  return res;
}

}  // namespace emalive::core
