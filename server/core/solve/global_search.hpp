#pragma once
// Cold-start global search: finds the best poses for one sample with no previous pose.
//
// The amplitudes are linear in the axis for a fixed position: A = M(p) o. For every point of a
// regular grid over the measurement ball the search takes the least-squares axis
// o* = (M^T M)^-1 M^T A, normalises it, and scores the residual |A - M o*/|o*||^2 (cheap: M and
// M^T M are tabulated once). The best grid-local minima are then refined by the local LM solver,
// twelve probe starts around the best one added, duplicates merged, and the distinct minima
// returned sorted by cost.
//
// Calibration: the grid holds the ideal model; measured amplitudes are divided by cf for
// scoring, and the LM refinement uses cf itself, so one search serves every channel.
// Thread safety: search() is const; each caller passes its own scratch buffer.
#include <array>
#include <vector>

#include "server/core/solve/local_solver.hpp"

namespace emalive::core {

struct GlobalResult {
  std::array<LocalSolution, kMaxGlobalCandidates> candidates;  // sorted by cost, distinct
  int count = 0;
  int iterations = 0;  // LM iterations of all refinements
};

class GlobalSearch {
 public:
  GlobalSearch(const Ag500Model& model, const SolverOptions& options);

  // Floats of scratch space search() needs (allocate once per caller).
  std::size_t scratchSize() const { return blocks_ * kLanes; }
  void search(const Vec6& measured, const Vec6& cf, const LocalSolver& local, float* scratch,
              GlobalResult& out) const;

  std::size_t gridPoints() const { return points_; }

 private:
  static void addDistinct(const LocalSolution& s, GlobalResult& out);
  std::size_t points_ = 0;
  int candidates_;
  double probe_mm_;
  // Blocks of kLanes points, each block coefficient-major (structure of arrays inside the block,
  // so the scoring loop vectorises): coefficient k of point j at
  // ((j / kLanes) * kCoefficients + k) * kLanes + j % kLanes. Coefficients: position (3),
  // M (6x3 row-major, 18), M^T M and its inverse (symmetric xx xy xz yy yz zz, 6 + 6).
  static constexpr int kLanes = 8;
  static constexpr int kPos = 0, kM = 3, kG = 21, kGinv = 27, kCoefficients = 33;
  std::size_t blocks_ = 0;
  std::vector<float> table_;
  float at(std::size_t j, int k) const { return table_[((j / kLanes) * kCoefficients + k) * kLanes + j % kLanes]; }
  // The 6 face neighbours of each point (index, or -1 outside the ball).
  std::vector<std::array<int, 6>> neighbours_;
};

}  // namespace emalive::core
