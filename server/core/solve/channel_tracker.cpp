#include "server/core/solve/channel_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace emalive::core {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SensorPose nanPose() {
  SensorPose p;
  p.p_mm = Vec3::Constant(kNaN);
  p.axis = Vec3::Constant(kNaN);
  return p;
}

// Poses closer than this count as the same solution (the warm result re-found by a restart).
constexpr double kSameSolution_mm = 0.01;

}  // namespace

const char* statusName(SolveStatus status) {
  switch (status) {
    case SolveStatus::Converged: return "converged";
    case SolveStatus::Recovered: return "recovered";
    case SolveStatus::Uncertain: return "uncertain";
    case SolveStatus::Failed: return "failed";
    case SolveStatus::MissingInput: return "missing input";
  }
  return "?";
}

const char* inputIssueName(InputIssue issue) {
  switch (issue) {
    case InputIssue::None: return "none";
    case InputIssue::NonFinite: return "non-finite amplitude";
    case InputIssue::Dead: return "dead channel";
    case InputIssue::Saturated: return "saturated amplitude";
  }
  return "?";
}

ChannelTracker::ChannelTracker(const GlobalSearch& search, const Ag500Model& model, const SolverOptions& options,
                               const Vec6& cf)
    : search_(search), local_(model, options), options_(options), cf_(cf), scratch_(search.scratchSize()) {}

void ChannelTracker::reset() {
  tracking_ = false;
  have_before_ = false;
  ambiguity_left_ = 0;
  since_check_ = 0;
  typical_rms_ = -1;
  cold_failures_ = 0;
  cold_interval_ = 0;
  cold_wait_ = 0;
}

double ChannelTracker::rmsThreshold() const {
  if (typical_rms_ < 0) return options_.rms_check;
  return std::min(options_.rms_check, std::max(options_.rms_check_floor, options_.rms_check_factor * typical_rms_));
}

double ChannelTracker::positionSigma_mm(const LocalSolution& s) const {
  return options_.noise_digits / 2500.0 * positionSigmaPerUnitNoise(s.normal);
}

InputIssue ChannelTracker::checkInput(const Vec6& a) const {
  if (!a.allFinite()) return InputIssue::NonFinite;
  const double peak = a.cwiseAbs().maxCoeff();
  if (peak < options_.dead_amplitude) return InputIssue::Dead;
  if (peak >= options_.saturation_amplitude) return InputIssue::Saturated;
  return InputIssue::None;
}

SensorPose ChannelTracker::prediction() const {
  if (!options_.predict_constant_velocity || !have_before_ || last_.sample - before_.sample != 1) return last_.pose;
  const double k = static_cast<double>(sample_ - last_.sample);
  SensorPose p;
  p.p_mm = last_.pose.p_mm + k * (last_.pose.p_mm - before_.pose.p_mm);
  p.axis = (last_.pose.axis + k * (last_.pose.axis - before_.pose.axis)).normalized();
  return p;
}

bool ChannelTracker::plausibleMove(const SensorPose& pose) const {
  const double elapsed_s = static_cast<double>(sample_ - last_.sample) / options_.sample_rate_hz;
  return (pose.p_mm - last_.pose.p_mm).norm() <= options_.max_speed_mm_per_s * elapsed_s + options_.jump_margin_mm;
}

bool ChannelTracker::inVolume(const SensorPose& pose) const {
  return pose.p_mm.norm() <= options_.max_radius_mm;
}

void ChannelTracker::accept(const SensorPose& pose, double rms, bool continuous) {
  // A slow, outlier-limited running level: one bad sample cannot raise the check threshold.
  typical_rms_ = typical_rms_ < 0 ? rms : typical_rms_ + 0.02 * (std::min(rms, 3 * typical_rms_) - typical_rms_);
  if (tracking_ && continuous) {
    before_ = last_;
    have_before_ = true;
  } else {
    have_before_ = false;
  }
  last_.pose = pose;
  last_.sample = sample_;
  tracking_ = true;
}

void ChannelTracker::noteMiss() {
  if (tracking_ && sample_ - last_.sample > options_.max_gap_samples) {
    tracking_ = false;
    have_before_ = false;
  }
}

SolveSummary ChannelTracker::solve(const Vec6& amplitudes) {
  ++sample_;
  // The backoff counts samples, with input or not: the bound on finding a returning coil is in
  // samples since it returned.
  const bool skip_search = !tracking_ && cold_wait_ > 0;
  if (skip_search) --cold_wait_;
  SolveSummary out;
  out.input_issue = checkInput(amplitudes);
  if (out.input_issue != InputIssue::None) {
    out.status = SolveStatus::MissingInput;
    out.pose = nanPose();
    out.rms = kNaN;
    out.position_sigma_mm = kNaN;
    noteMiss();
    return out;
  }
  if (!tracking_) return coldStart(amplitudes, skip_search);
  const LocalSolution warm = local_.solve(amplitudes, cf_, prediction());
  const bool periodic = options_.periodic_check_interval > 0 && ++since_check_ >= options_.periodic_check_interval;
  const double sigma = positionSigma_mm(warm);
  const bool good = rmsFromCost(warm.cost) <= rmsThreshold() && inVolume(warm.pose) && plausibleMove(warm.pose) &&
                    sigma <= options_.check_position_sigma_mm;
  if (good && ambiguity_left_ == 0 && !periodic) {
    out.status = SolveStatus::Converged;
    out.pose = warm.pose;
    out.rms = rmsFromCost(warm.cost);
    out.iterations = warm.iterations;
    out.position_sigma_mm = sigma;
    accept(warm.pose, out.rms, true);
    return out;
  }
  return crossCheck(amplitudes, &warm, warm.iterations);
}

SolveSummary ChannelTracker::coldStart(const Vec6& a, bool skip_search) {
  if (skip_search) {
    SolveSummary out;
    out.status = SolveStatus::Failed;
    out.pose = nanPose();
    out.rms = kNaN;
    out.position_sigma_mm = kNaN;
    return out;
  }
  SolveSummary out = crossCheck(a, nullptr, 0);
  if (out.status != SolveStatus::Failed) {
    cold_failures_ = cold_interval_ = cold_wait_ = 0;
  } else if (options_.search_backoff_after > 0 && ++cold_failures_ >= options_.search_backoff_after) {
    cold_interval_ = std::min(options_.search_backoff_max_interval, cold_interval_ == 0 ? 2 : 2 * cold_interval_);
    cold_wait_ = cold_interval_ - 1;
  }
  return out;
}

SolveSummary ChannelTracker::crossCheck(const Vec6& a, const LocalSolution* warm, int iterations_so_far) {
  SolveSummary out;
  out.global_search = true;
  since_check_ = 0;
  if (ambiguity_left_ > 0) --ambiguity_left_;
  search_.search(a, cf_, local_, scratch_.data(), global_);
  out.iterations = iterations_so_far + global_.iterations;

  // Candidates: the global minima, the warm solution, a restart from the last good pose.
  std::array<LocalSolution, kMaxGlobalCandidates + 2> cand;
  int n = 0;
  auto add = [&](const LocalSolution& s) {
    if (std::isfinite(s.cost) && inVolume(s.pose)) cand[n++] = s;
  };
  for (int i = 0; i < global_.count; ++i) add(global_.candidates[i]);
  if (warm) {
    add(*warm);
    const LocalSolution restart = local_.solve(a, cf_, last_.pose);
    out.iterations += restart.iterations;
    add(restart);
  }
  if (n == 0) {
    out.status = SolveStatus::Failed;
    out.pose = nanPose();
    out.rms = kNaN;
    out.position_sigma_mm = kNaN;
    noteMiss();
    return out;
  }
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (cand[i].cost < cand[best].cost) best = i;
  const double best_rms = rmsFromCost(cand[best].cost);
  const double near_rms = options_.rms_near_ratio * best_rms + options_.rms_near_abs;
  auto isNear = [&](int i) { return rmsFromCost(cand[i].cost) <= near_rms; };
  // Continuity between near-equal candidates: the one nearest the prediction within the speed bound.
  int chosen = best;
  if (tracking_) {
    const SensorPose pred = prediction();
    double nearest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (!isNear(i) || !plausibleMove(cand[i].pose)) continue;
      const double d = (cand[i].pose.p_mm - pred.p_mm).norm();
      if (d < nearest) nearest = d, chosen = i;
    }
  }
  const LocalSolution& c = cand[chosen];
  out.rms = rmsFromCost(c.cost);
  const double limit = tracking_ ? options_.rms_fail : options_.rms_start;
  if (out.rms > limit) {
    out.status = SolveStatus::Failed;
    out.pose = nanPose();
    out.position_sigma_mm = kNaN;
    noteMiss();
    return out;
  }
  out.pose = c.pose;
  out.position_sigma_mm = positionSigma_mm(c);
  double competitor = 0;
  for (int i = 0; i < n; ++i) {
    if (!isNear(i)) continue;
    const double d = (cand[i].pose.p_mm - c.pose.p_mm).norm();
    if (d > options_.ambiguity_distance_mm && d > competitor) competitor = d;
  }
  const bool continuous = tracking_ && plausibleMove(c.pose);
  // A cold start whose rms the configured noise level does not explain (one digit gives rms
  // ~0.41 |N(0,1)| at the true pose) may sit on a near-exact false branch whose true neighbour
  // the search missed: uncertain, and the following samples are cross-checked.
  const bool unexplained_start = !tracking_ && out.rms > 4 * options_.noise_digits / std::sqrt(6.0);
  // Leaving a warm solution that still fits acceptably for a better one far away: both
  // branches explain the data, so the switch is not certain either way.
  const bool contested_jump = warm && std::isfinite(warm->cost) && rmsFromCost(warm->cost) <= rmsThreshold() &&
                              (warm->pose.p_mm - c.pose.p_mm).norm() > options_.ambiguity_distance_mm;
  if (competitor > 0 || unexplained_start || contested_jump ||
      out.position_sigma_mm > options_.max_position_sigma_mm) {
    out.status = SolveStatus::Uncertain;
    out.competitor_distance_mm = competitor;
    if (competitor > 0 || unexplained_start || contested_jump) ambiguity_left_ = options_.ambiguity_window;
  } else if (!tracking_) {
    out.status = SolveStatus::Converged;  // an unambiguous cold start
  } else {
    const bool warm_ok = warm && rmsFromCost(warm->cost) <= rmsThreshold() && inVolume(warm->pose) &&
                         plausibleMove(warm->pose) && (warm->pose.p_mm - c.pose.p_mm).norm() <= kSameSolution_mm;
    out.status = warm_ok ? SolveStatus::Converged : SolveStatus::Recovered;
  }
  accept(c.pose, out.rms, continuous);
  return out;
}

}  // namespace emalive::core
