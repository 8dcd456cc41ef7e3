#include "server/core/rig/live_palate.hpp"

#include <cmath>
#include <stdexcept>

namespace emalive::core::rig {

std::string LivePalateOptions::validate() const {
  if (!std::isfinite(x_min_mm) || !std::isfinite(x_max_mm) || !(x_min_mm < x_max_mm))
    return "live palate: x_min_mm must be < x_max_mm";
  if (!(bin_mm > 0.0) || (x_max_mm - x_min_mm) / bin_mm > 1e6)
    return "live palate: bin_mm must be > 0 (and give at most 10^6 bins)";
  if (!(max_abs_y_mm >= 0.0)) return "live palate: max_abs_y_mm must be >= 0";
  if (!(smooth_mm >= 0.0) || !std::isfinite(smooth_mm)) return "live palate: smooth_mm must be >= 0";
  if (!(max_gap_mm >= 0.0)) return "live palate: max_gap_mm must be >= 0";
  return {};
}

LivePalateEstimator::LivePalateEstimator(LivePalateOptions options) : options_(options) {
  if (std::string m = options_.validate(); !m.empty()) throw std::invalid_argument(m);
  bins_.resize(static_cast<std::size_t>(std::ceil((options_.x_max_mm - options_.x_min_mm) / options_.bin_mm)));
}

int LivePalateEstimator::binOf(double x) const {
  if (!(x >= options_.x_min_mm && x < options_.x_max_mm)) return -1;
  const int b = static_cast<int>((x - options_.x_min_mm) / options_.bin_mm);
  return b < static_cast<int>(bins_.size()) ? b : -1;
}

void LivePalateEstimator::add(const Eigen::Vector3d& p) {
  const int b = p.allFinite() && std::abs(p.y()) <= options_.max_abs_y_mm ? binOf(p.x()) : -1;
  if (b < 0) {
    ++rejected_;
    return;
  }
  ++samples_;
  Bin& bin = bins_[b];
  if (bin.count == 0 || p.z() > bin.z) {
    bin.x = p.x(), bin.z = p.z();
    ++version_;
  }
  ++bin.count;
}

void LivePalateEstimator::add(const Eigen::Matrix3Xd& coils) {
  for (Eigen::Index c = 0; c < coils.cols(); ++c) add(Eigen::Vector3d(coils.col(c)));
}

void LivePalateEstimator::reset() {
  for (Bin& b : bins_) b = Bin{};
  samples_ = rejected_ = 0;
  ++version_;
}

double LivePalateEstimator::rawTopAt(double x_mm) const {
  const int b = binOf(x_mm);
  return b >= 0 && bins_[b].count > 0 ? bins_[b].z : std::nan("");
}

void LivePalateEstimator::snapshot(LivePalateSnapshot& out) const {
  out.points_mm.clear();
  out.segment_starts.clear();
  out.samples = samples_;
  out.rejected = rejected_;
  out.version = version_;
  out.bins_covered = 0;
  out.x_min_mm = out.x_max_mm = 0.0;
  out.coverage = 0.0;
  // Covered bins, anterior (high x) first.
  const int nb = static_cast<int>(bins_.size());
  int first = -1, last = -1;
  for (int b = nb - 1; b >= 0; --b)
    if (bins_[b].count > 0) {
      if (first < 0) first = b;
      last = b;
      ++out.bins_covered;
    }
  if (first < 0) return;
  out.x_max_mm = bins_[first].x;
  out.x_min_mm = bins_[last].x;
  out.coverage = double(out.bins_covered) / double(first - last + 1);

  const double s = options_.smooth_mm;
  const int reach = s > 0 ? static_cast<int>(std::ceil(4.0 * s / options_.bin_mm)) : 0;
  double prev_x = 0.0;
  for (int b = first; b >= last; --b) {
    const Bin& c = bins_[b];
    if (c.count == 0) continue;
    if (out.points_mm.empty() || prev_x - c.x > options_.max_gap_mm)
      out.segment_starts.push_back(static_cast<int>(out.points_mm.size()));
    prev_x = c.x;
    // Weighted line z = z0 + slope·(x − x0) through the neighbouring envelope points; its
    // intercept at x0 is the smoothed height.
    double sw = 0, sx = 0, sxx = 0, sz = 0, sxz = 0;
    for (int k = std::max(0, b - reach); k <= std::min(nb - 1, b + reach); ++k) {
      const Bin& q = bins_[k];
      if (q.count == 0) continue;
      const double d = q.x - c.x;
      if (s > 0 && std::abs(d) > 4.0 * s) continue;
      const double w = s > 0 ? std::exp(-0.5 * d * d / (s * s)) : (k == b ? 1.0 : 0.0);
      sw += w, sx += w * d, sxx += w * d * d, sz += w * q.z, sxz += w * d * q.z;
    }
    const double det = sw * sxx - sx * sx;
    double z = det > 1e-12 * sw * sw ? (sxx * sz - sx * sxz) / det : sz / sw;
    // Every sample lies on or below the palate, so nothing supports a height above the highest
    // sample nearby: at a segment's end the local line would otherwise extrapolate upwards.
    double cap = c.z;
    for (int k = std::max(0, b - 1); k <= std::min(nb - 1, b + 1); ++k)
      if (bins_[k].count > 0) cap = std::max(cap, bins_[k].z);
    out.points_mm.emplace_back(c.x, 0.0, std::min(z, cap));
  }
}

LivePalateSnapshot LivePalateEstimator::snapshot() const {
  LivePalateSnapshot s;
  snapshot(s);
  return s;
}

}  // namespace emalive::core::rig
