#include "server/core/solve/palate_contour.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core {

PalateTraceAccumulator::PalateTraceAccumulator(PalateOptions options) : options_(options) {}

void PalateTraceAccumulator::add(const Eigen::Vector3d& p) {
  if (!p.allFinite()) {
    ++skipped_;
    return;
  }
  ++used_;
  abs_y_sum_ += std::abs(p.y());
  const long key = static_cast<long>(std::floor(p.x() / options_.bin_mm));
  Bin& b = bins_[key];
  if (b.count == 0 || p.z() > b.top.z()) b.top = p;
  ++b.count;
}

std::optional<PalateContour> PalateTraceAccumulator::finish(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return std::nullopt;
  };
  if (!(options_.bin_mm > 0) || !(options_.spacing_mm > 0) || !(options_.smooth_mm >= 0))
    return fail("bin, spacing and smoothing widths must be positive");
  // Envelope, anterior (high x) first.
  std::vector<Eigen::Vector3d> env;
  for (auto it = bins_.rbegin(); it != bins_.rend(); ++it)
    if (it->second.count >= options_.min_points_per_bin) env.push_back(it->second.top);
  if (env.size() < 3) return fail("the trace covers fewer than 3 bins along x (not a palate trace?)");

  // Local linear regression of y and z on x at each envelope point's x.
  std::vector<Eigen::Vector3d> smooth(env.size());
  const double s = options_.smooth_mm;
  for (std::size_t i = 0; i < env.size(); ++i) {
    const double x0 = env[i].x();
    if (s == 0) {
      smooth[i] = env[i];
      continue;
    }
    double sw = 0, sx = 0, sxx = 0, sy = 0, sxy = 0, sz = 0, sxz = 0;
    for (const auto& p : env) {
      const double d = p.x() - x0;
      if (std::abs(d) > 4 * s) continue;
      const double w = std::exp(-0.5 * d * d / (s * s));
      sw += w, sx += w * d, sxx += w * d * d;
      sy += w * p.y(), sxy += w * d * p.y();
      sz += w * p.z(), sxz += w * d * p.z();
    }
    const double det = sw * sxx - sx * sx;
    double y, z;
    if (det > 1e-12 * sw * sw) {  // intercept of the weighted line at d = 0
      y = (sxx * sy - sx * sxy) / det;
      z = (sxx * sz - sx * sxz) / det;
    } else {
      y = sy / sw;
      z = sz / sw;
    }
    smooth[i] = {x0, y, z};
  }

  // Equal arc-length resampling.
  PalateContour out;
  std::vector<double> arc(smooth.size(), 0.0);
  for (std::size_t i = 1; i < smooth.size(); ++i) arc[i] = arc[i - 1] + (smooth[i] - smooth[i - 1]).norm();
  out.length_mm = arc.back();
  std::size_t seg = 0;
  for (double a = 0; a <= out.length_mm + 1e-9; a += options_.spacing_mm) {
    while (seg + 2 < smooth.size() && arc[seg + 1] < a) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double f = len > 0 ? std::clamp((a - arc[seg]) / len, 0.0, 1.0) : 0.0;
    out.points_mm.push_back(smooth[seg] + f * (smooth[seg + 1] - smooth[seg]));
  }
  if ((out.points_mm.back() - smooth.back()).norm() > 1e-6 * options_.spacing_mm) out.points_mm.push_back(smooth.back());
  out.samples_used = used_;
  out.samples_skipped = skipped_;
  out.x_max_mm = env.front().x();
  out.x_min_mm = env.back().x();
  out.mean_abs_y_mm = used_ ? abs_y_sum_ / used_ : 0;
  return out;
}

}  // namespace emalive::core
