#include "server/core/solve/head_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "server/core/model/orientation.hpp"
#include "server/core/solve/head_kabsch.hpp"

namespace emalive::core {

HeadTracker::HeadTracker(HeadFrame frame, HeadFitOptions options)
    : frame_(std::move(frame)), options_(options) {
  dir_weight_ = options_.direction_weight_mm2 > 0 ? options_.direction_weight_mm2
                                                  : frame_.direction_weight_mm2;
}

bool HeadTracker::fitSubset(const std::vector<CoilPose>& poses, std::uint32_t use,
                            Eigen::Isometry3d& T) const {
  KabschInput in;
  for (std::size_t k = 0; k < frame_.references.size(); ++k) {
    if (!((use >> k) & 1u)) continue;
    const HeadReferenceCoil& r = frame_.references[k];
    const CoilPose& p = poses[r.channel];
    in.addPoint(r.pos_mm, p.pos_mm, r.weight);
    if (options_.use_axes) in.addDirection(r.axis, p.axis.normalized(), r.weight * dir_weight_);
  }
  const KabschResult k = weightedKabsch(in);
  if (k.ok) T = k.T_to_from;
  return k.ok;
}

HeadFit HeadTracker::fit(const std::vector<CoilPose>& poses) const {
  HeadFit out;
  const std::size_t n = frame_.references.size();
  out.coil_residual_mm.assign(n, std::nan(""));
  out.coil_residual_deg.assign(n, std::nan(""));
  std::uint32_t valid = 0;
  int nvalid = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int c = frame_.references[k].channel;
    if (c >= 0 && c < static_cast<int>(poses.size()) && poses[c].valid()) {
      valid |= 1u << k;
      ++nvalid;
    } else {
      out.missing |= 1u << k;
    }
  }
  auto residuals = [&](const Eigen::Isometry3d& T, std::size_t k, double& d_mm, double& a_deg) {
    const HeadReferenceCoil& r = frame_.references[k];
    const CoilPose& p = poses[r.channel];
    d_mm = (T * r.pos_mm - p.pos_mm).norm();
    a_deg = angleBetween_deg(T.linear() * r.axis, p.axis);
  };

  std::uint32_t use = valid;
  if (nvalid >= 3) {
    // Drop the worst offender while it exceeds the thresholds and three or more coils remain:
    // a drifting coil pulls any fit that includes it, so the others' leave-one-out residuals
    // are inflated too, but its own (from clean coils only) is the largest.
    std::uint32_t kept = valid;
    for (int nkept = nvalid; nkept >= 3; --nkept) {
      double worst = 1.0;
      std::size_t worst_k = n;
      for (std::size_t k = 0; k < n; ++k) {
        if (!((kept >> k) & 1u)) continue;
        Eigen::Isometry3d T;
        if (!fitSubset(poses, kept & ~(1u << k), T)) continue;
        double d, a;
        residuals(T, k, d, a);
        double score = d / options_.flag_position_mm;
        if (options_.use_axes) score = std::max(score, a / options_.flag_angle_deg);
        if (score > worst) worst = score, worst_k = k;
      }
      if (worst_k == n) break;
      out.flagged |= 1u << worst_k;
      kept &= ~(1u << worst_k);
    }
    use = kept;
  } else if (nvalid == 2) {
    std::size_t a = n, b = n;
    for (std::size_t k = 0; k < n; ++k)
      if ((valid >> k) & 1u) (a == n ? a : b) = k;
    const auto& ra = frame_.references[a];
    const auto& rb = frame_.references[b];
    const CoilPose& pa = poses[ra.channel];
    const CoilPose& pb = poses[rb.channel];
    const double dd = std::abs((pa.pos_mm - pb.pos_mm).norm() - (ra.pos_mm - rb.pos_mm).norm());
    const double da = std::abs(angleBetween_deg(pa.axis, pb.axis) - angleBetween_deg(ra.axis, rb.axis));
    if (dd > options_.flag_position_mm || (options_.use_axes && da > options_.flag_angle_deg))
      out.flagged = valid;
  }

  Eigen::Isometry3d T;
  if (!fitSubset(poses, use, T)) return out;
  out.ok = true;
  out.T_autokal_head = T;
  double e2 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!((valid >> k) & 1u)) continue;
    residuals(T, k, out.coil_residual_mm[k], out.coil_residual_deg[k]);
    if ((use >> k) & 1u) {
      e2 += out.coil_residual_mm[k] * out.coil_residual_mm[k];
      out.max_residual_mm = std::max(out.max_residual_mm, out.coil_residual_mm[k]);
      ++out.used;
    }
  }
  out.residual_mm = std::sqrt(e2 / std::max(out.used, 1));
  return out;
}

CoilPose HeadTracker::toHead(const HeadFit& fit, const CoilPose& autokal) {
  if (!fit.ok || !autokal.valid()) return CoilPose::missing();
  const Eigen::Isometry3d inv = fit.T_autokal_head.inverse();
  return {inv * autokal.pos_mm, inv.linear() * autokal.axis};
}

}  // namespace emalive::core
