#include "server/core/solve/global_search.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace emalive::core {

GlobalSearch::GlobalSearch(const Ag500Model& model, const SolverOptions& options)
    : candidates_(options.global_candidates), probe_mm_(options.probe_distance_mm) {
  const int half = static_cast<int>(std::floor(options.volume_radius_mm / options.grid_spacing_mm));
  const int n = 2 * half + 1;
  std::vector<int> index(static_cast<std::size_t>(n) * n * n, -1);
  auto cell = [n](int i, int j, int k) { return (static_cast<std::size_t>(i) * n + j) * n + k; };
  const double r2max = options.volume_radius_mm * options.volume_radius_mm;
  std::array<std::vector<float>, kCoefficients> columns;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const Vec3 p = options.grid_spacing_mm * Vec3(i - half, j - half, k - half);
        if (p.squaredNorm() > r2max + 1e-9) continue;
        index[cell(i, j, k)] = static_cast<int>(points_++);
        Eigen::Matrix<double, 6, 3> M;
        // Column c of M = amplitudes of a unit axis along c (the model is linear in the axis).
        for (int c = 0; c < 3; ++c) M.col(c) = model.amplitudes(p, Vec3::Unit(c));
        const Mat3 G = M.transpose() * M;
        const Mat3 Gi = G.inverse();
        for (int c = 0; c < 3; ++c) columns[kPos + c].push_back(static_cast<float>(p[c]));
        for (int row = 0; row < 6; ++row)
          for (int c = 0; c < 3; ++c) columns[kM + row * 3 + c].push_back(static_cast<float>(M(row, c)));
        const int sym[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
        for (int s = 0; s < 6; ++s) {
          columns[kG + s].push_back(static_cast<float>(G(sym[s][0], sym[s][1])));
          columns[kGinv + s].push_back(static_cast<float>(Gi(sym[s][0], sym[s][1])));
        }
      }
    }
  }
  // Pack into blocks; padding points (M = 0, G = I) score |a|^2 and are never reported.
  blocks_ = (points_ + kLanes - 1) / kLanes;
  table_.assign(blocks_ * kCoefficients * kLanes, 0.0f);
  for (std::size_t j = 0; j < blocks_ * kLanes; ++j) {
    for (int k = 0; k < kCoefficients; ++k) {
      float v = 0;
      if (j < points_) {
        v = columns[k][j];
      } else if (k == kG || k == kG + 3 || k == kG + 5 || k == kGinv || k == kGinv + 3 || k == kGinv + 5) {
        v = 1;
      }
      table_[((j / kLanes) * kCoefficients + k) * kLanes + j % kLanes] = v;
    }
  }
  neighbours_.resize(points_);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const int self = index[cell(i, j, k)];
        if (self < 0) continue;
        auto at = [&](int a, int b, int c) {
          if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n) return -1;
          return index[cell(a, b, c)];
        };
        neighbours_[self] = {at(i - 1, j, k), at(i + 1, j, k), at(i, j - 1, k),
                             at(i, j + 1, k), at(i, j, k - 1), at(i, j, k + 1)};
      }
    }
  }
}

void GlobalSearch::search(const Vec6& measured, const Vec6& cf, const LocalSolver& local, float* scratch,
                          GlobalResult& out) const {
  out.count = 0;
  out.iterations = 0;
  float a[6];
  for (int t = 0; t < 6; ++t) a[t] = static_cast<float>(measured[t] / cf[t]);
  float aa = 0;
  for (int t = 0; t < 6; ++t) aa += a[t] * a[t];
  // Score every grid point, block by block; the lane loop vectorises.
  for (std::size_t blk = 0; blk < blocks_; ++blk) {
    const float* __restrict t = table_.data() + blk * kCoefficients * kLanes;
    float* __restrict score = scratch + blk * kLanes;
    auto c = [t](int k, int l) { return t[k * kLanes + l]; };
    for (int l = 0; l < kLanes; ++l) {
      float b[3];
      for (int k = 0; k < 3; ++k) {
        b[k] = c(kM + k, l) * a[0] + c(kM + 3 + k, l) * a[1] + c(kM + 6 + k, l) * a[2] + c(kM + 9 + k, l) * a[3] +
               c(kM + 12 + k, l) * a[4] + c(kM + 15 + k, l) * a[5];
      }
      const float ox = c(kGinv, l) * b[0] + c(kGinv + 1, l) * b[1] + c(kGinv + 2, l) * b[2];
      const float oy = c(kGinv + 1, l) * b[0] + c(kGinv + 3, l) * b[1] + c(kGinv + 4, l) * b[2];
      const float oz = c(kGinv + 2, l) * b[0] + c(kGinv + 4, l) * b[1] + c(kGinv + 5, l) * b[2];
      const float inv = 1.0f / std::sqrt(ox * ox + oy * oy + oz * oz + 1e-30f);
      const float ux = ox * inv, uy = oy * inv, uz = oz * inv;
      const float quad = c(kG, l) * ux * ux + c(kG + 3, l) * uy * uy + c(kG + 5, l) * uz * uz +
                         2.0f * (c(kG + 1, l) * ux * uy + c(kG + 2, l) * ux * uz + c(kG + 4, l) * uy * uz);
      score[l] = aa - 2.0f * (b[0] * ux + b[1] * uy + b[2] * uz) + quad;
    }
  }
  const std::size_t np = points_;
  // The best grid-local minima (face neighbours), kept in a small sorted array.
  std::array<int, kMaxGlobalCandidates> best;
  std::array<float, kMaxGlobalCandidates> best_score;
  int nbest = 0;
  for (std::size_t j = 0; j < np; ++j) {
    const float s = scratch[j];
    if (nbest == candidates_ && s >= best_score[nbest - 1]) continue;
    bool minimum = true;
    for (int nb : neighbours_[j]) {
      if (nb >= 0 && scratch[nb] < s) {
        minimum = false;
        break;
      }
    }
    if (!minimum) continue;
    int pos = nbest < candidates_ ? nbest++ : nbest - 1;
    while (pos > 0 && best_score[pos - 1] > s) {
      best[pos] = best[pos - 1];
      best_score[pos] = best_score[pos - 1];
      --pos;
    }
    best[pos] = static_cast<int>(j);
    best_score[pos] = s;
  }
  // Refine each, merge duplicates (same minimum reached from two starts), sort by cost.
  for (int c = 0; c < nbest; ++c) {
    const int j = best[c];
    Vec3 o, b = Vec3::Zero();
    for (int k = 0; k < 3; ++k)
      for (int t = 0; t < 6; ++t) b[k] += at(j, kM + t * 3 + k) * a[t];
    Mat3 Gi;
    const int sym[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Gi(r, c) = at(j, kGinv + sym[r][c]);
    o = Gi * b;
    if (!(o.norm() > 0)) o = Vec3::UnitX();
    SensorPose start;
    start.p_mm = Vec3(at(j, kPos), at(j, kPos + 1), at(j, kPos + 2));
    start.axis = o.normalized();
    addDistinct(local.solve(measured, cf, start), out);
  }
  auto byCost = [](const LocalSolution& x, const LocalSolution& y) { return x.cost < y.cost; };
  std::sort(out.candidates.begin(), out.candidates.begin() + out.count, byCost);
  // Probes around the best minimum: near-exact false branches lie a few mm to a few cm from the
  // true pose, sometimes in a basin the grid missed; twelve starts (at 1 and 2.5 probe distances
  // along each axis) find the neighbour if any.
  if (out.count > 0 && probe_mm_ > 0) {
    const SensorPose centre = out.candidates[0].pose;
    for (int k = 0; k < 12; ++k) {
      SensorPose start = centre;
      start.p_mm[k / 2 % 3] += (k % 2 ? -1 : 1) * (k < 6 ? probe_mm_ : 2.5 * probe_mm_);
      addDistinct(local.solve(measured, cf, start), out);
    }
    std::sort(out.candidates.begin(), out.candidates.begin() + out.count, byCost);
  }
}

void GlobalSearch::addDistinct(const LocalSolution& s, GlobalResult& out) {
  out.iterations += s.iterations;
  if (!std::isfinite(s.cost)) return;
  for (int k = 0; k < out.count; ++k) {
    LocalSolution& e = out.candidates[k];
    if ((e.pose.p_mm - s.pose.p_mm).norm() < 0.5 && e.pose.axis.dot(s.pose.axis) > 0.99) {
      if (s.cost < e.cost) e = s;
      return;
    }
  }
  if (out.count < kMaxGlobalCandidates) {
    out.candidates[out.count++] = s;
  } else if (s.cost < out.candidates[out.count - 1].cost) {
    out.candidates[out.count - 1] = s;  // full: replace the worst (the array is sorted)
  }
}

}  // namespace emalive::core
