#include "server/core/solve/frame_solver.hpp"

namespace emalive::core {

FrameSolver::FrameSolver(const SolverOptions& options, T6Polarity polarity, const std::vector<Vec6>& cf)
    : model_(polarity), search_(std::make_unique<GlobalSearch>(model_, options)) {
  trackers_.reserve(cf.size());
  for (const Vec6& f : cf) trackers_.emplace_back(*search_, model_, options, f);
}

FrameSolver::FrameSolver(const SolverOptions& options, T6Polarity polarity, int channels)
    : FrameSolver(options, polarity, std::vector<Vec6>(channels, Vec6::Ones())) {}

void FrameSolver::solveFrame(const float* amplitudes, SolveSummary* out) {
  for (int c = 0; c < channels(); ++c) {
    Vec6 a;
    for (int t = 0; t < 6; ++t) a[t] = amplitudes[6 * c + t];
    out[c] = trackers_[c].solve(a);
  }
}

}  // namespace emalive::core
