#include "server/core/targets/target_scorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "protocol/math_constants.hpp"
#include "server/core/targets/midsagittal_section.hpp"

namespace emalive::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxStepS = 1.0;  // longer steps between frames: a seek or loop, not time spent

std::vector<int> buildSchedule(const TargetSet& set) {
  std::vector<int> out;
  if (!set.sequence) return out;
  const TargetSequence& s = *set.sequence;
  std::vector<int> order;
  for (const std::string& name : s.order)
    for (std::size_t i = 0; i < set.targets.size(); ++i)
      if (set.targets[i].name == name) order.push_back(static_cast<int>(i));
  if (s.interleave) {
    for (int k = 0; k < s.trials; ++k) out.insert(out.end(), order.begin(), order.end());
  } else {
    for (int t : order) out.insert(out.end(), static_cast<std::size_t>(s.trials), t);
  }
  return out;
}

}  // namespace

double targetScore(double d, double radius, double outer) {
  if (!(d >= 0)) return 0.0;  // NaN
  if (d <= radius) return 1.0;
  if (d >= outer) return 0.0;
  return (outer - d) / (outer - radius);
}

Eigen::Vector3d targetCentre(const Target& t, double t_s) {
  if (t.oscillate) {
    const OscillatingPath& o = *t.oscillate;
    const double u = 0.5 * (1.0 - std::cos(2.0 * kPi * o.frequency_hz * t_s));
    return o.from_mm + u * (o.to_mm - o.from_mm);
  }
  if (t.trajectory && !t.trajectory->t_s.empty()) {
    const TrajectoryPath& r = *t.trajectory;
    const double end = r.t_s.back();
    double at = t_s;
    if (r.loop && end > 0) at = std::fmod(std::max(0.0, t_s), end);
    if (at <= r.t_s.front()) return r.centre_mm.front();
    if (at >= end) return r.centre_mm.back();
    const auto it = std::upper_bound(r.t_s.begin(), r.t_s.end(), at);
    const std::size_t k = static_cast<std::size_t>(it - r.t_s.begin());
    const double span = r.t_s[k] - r.t_s[k - 1];
    const double w = span > 0 ? (at - r.t_s[k - 1]) / span : 0.0;
    return (1 - w) * r.centre_mm[k - 1] + w * r.centre_mm[k];
  }
  return t.center_mm;
}

const char* toString(TargetEventKind k) {
  switch (k) {
    case TargetEventKind::Enter: return "enter";
    case TargetEventKind::Hit: return "hit";
    case TargetEventKind::Leave: return "leave";
    case TargetEventKind::TrialStart: return "trial_start";
    case TargetEventKind::TrialEnd: return "trial_end";
    case TargetEventKind::SequenceEnd: return "sequence_end";
  }
  return "enter";
}

const char* toString(SequenceState s) {
  switch (s) {
    case SequenceState::None: return "none";
    case SequenceState::Ready: return "ready";
    case SequenceState::Running: return "running";
    case SequenceState::Paused: return "paused";
    case SequenceState::Done: return "done";
  }
  return "none";
}

TargetScorer::TargetScorer(TargetSet set)
    : set_(std::move(set)),
      schedule_(buildSchedule(set_)),
      per_(set_.targets.size()),
      state_(set_.sequence ? SequenceState::Ready : SequenceState::None) {}

bool TargetScorer::start() {
  restart_ = true;
  stop_pending_ = false;
  return true;
}

bool TargetScorer::pause() {
  if (state_ != SequenceState::Running || restart_) return false;
  state_ = SequenceState::Paused;
  return true;
}

bool TargetScorer::resume() {
  if (state_ != SequenceState::Paused) return false;
  state_ = SequenceState::Running;
  return true;
}

bool TargetScorer::stop() {
  if (state_ != SequenceState::Running && state_ != SequenceState::Paused && !restart_) return false;
  restart_ = false;
  stop_pending_ = true;
  return true;
}

TargetEvent TargetScorer::event(TargetEventKind kind, int target, const TargetFrameInput& in) const {
  TargetEvent e;
  e.kind = kind;
  e.target = target;
  e.seq = in.seq;
  e.t_device_s = in.t_device_s;
  e.trial = trial_number_;
  return e;
}

void TargetScorer::beginTrial(std::size_t index, const TargetFrameInput& in, std::vector<TargetEvent>& events) {
  next_trial_ = index + 1;
  trial_target_ = schedule_[index];
  trial_number_ = static_cast<int>(index) + 1;
  trial_start_s_ = clock_s_;
  resting_ = false;
  score_sum_ = peak_ = 0;
  score_frames_ = 0;
  trial_hit_ = false;
  time_to_hit_ = kNaN;
  per_[static_cast<std::size_t>(trial_target_)] = PerTarget{};  // an entry starts with this trial
  events.push_back(event(TargetEventKind::TrialStart, trial_target_, in));
}

void TargetScorer::endTrial(const TargetFrameInput& in, bool stopped, std::vector<TargetEvent>& events) {
  TargetEvent e = event(TargetEventKind::TrialEnd, trial_target_, in);
  e.hit = trial_hit_;
  e.time_to_hit_s = time_to_hit_;
  e.mean_score = score_frames_ ? score_sum_ / double(score_frames_) : 0.0;
  e.peak_score = peak_;
  e.stopped = stopped;
  events.push_back(e);
  per_[static_cast<std::size_t>(trial_target_)] = PerTarget{};
  trial_target_ = -1;
  resting_ = !stopped;
  rest_until_s_ = clock_s_ + set_.sequence->rest_s;
}

void TargetScorer::update(const TargetFrameInput& in, std::vector<TargetReading>& readings,
                          std::vector<TargetEvent>& events) {
  double dt = 0;
  if (last_t_) {
    dt = in.t_device_s - *last_t_;
    if (!(dt >= 0 && dt <= kMaxStepS)) dt = last_dt_;
  }
  last_t_ = in.t_device_s;
  last_dt_ = dt;

  const bool sequence = set_.sequence.has_value();
  if (stop_pending_) {
    stop_pending_ = false;
    if (trial_target_ >= 0) endTrial(in, true, events);
    resting_ = false;
    if (sequence) state_ = SequenceState::Ready;
  }
  if (restart_) {
    restart_ = false;
    clock_s_ = 0;
    for (PerTarget& p : per_) p = PerTarget{};
    if (sequence) {
      if (trial_target_ >= 0) endTrial(in, true, events);
      state_ = SequenceState::Running;
      trial_number_ = 0;
      if (!schedule_.empty()) beginTrial(0, in, events);
    }
  } else if (state_ == SequenceState::None || state_ == SequenceState::Running) {
    clock_s_ += dt;
  }
  if (state_ == SequenceState::Running && resting_ && clock_s_ >= rest_until_s_) {
    resting_ = false;
    if (next_trial_ < schedule_.size()) {
      beginTrial(next_trial_, in, events);
    } else {
      state_ = SequenceState::Done;
      events.push_back(event(TargetEventKind::SequenceEnd, -1, in));
    }
  }

  readings.resize(set_.targets.size());
  for (std::size_t i = 0; i < set_.targets.size(); ++i) {
    const Target& t = set_.targets[i];
    TargetReading& r = readings[i];
    const bool in_trial = trial_target_ == static_cast<int>(i);
    r.active = state_ == SequenceState::None || in_trial;
    r.centre_mm = targetCentre(t, clock_s_);
    if (t.shape == TargetShape::Contour) {
      const ContourDistance d = in.tongue_section ? contourDistance(*in.tongue_section, t.contour_segments_mm)
                                                  : ContourDistance{kNaN, kNaN};
      r.distance_mm = d.mean_mm;
      r.max_mm = d.max_mm;
    } else {
      const Eigen::Vector3d p = in.sensor_mm && i < in.sensor_mm->size() ? (*in.sensor_mm)[i]
                                                                          : Eigen::Vector3d::Constant(kNaN);
      r.distance_mm = p.allFinite() ? (p - r.centre_mm).norm() : kNaN;
      r.max_mm = r.distance_mm;
    }
    r.score = targetScore(r.distance_mm, t.radius_mm, t.outer_mm);
    r.inside = r.distance_mm <= t.radius_mm;  // false for NaN

    // Events and dwell only while the target counts: always without a sequence, during its
    // trial while the sequence runs.
    const bool counting = state_ == SequenceState::None || (in_trial && state_ == SequenceState::Running);
    if (!counting) continue;
    PerTarget& s = per_[i];
    if (r.inside && !s.inside) {
      s = PerTarget{true, clock_s_, false};
      events.push_back(event(TargetEventKind::Enter, static_cast<int>(i), in));
    } else if (!r.inside && s.inside) {
      s.inside = false;
      events.push_back(event(TargetEventKind::Leave, static_cast<int>(i), in));
    }
    if (s.inside && !s.hit_this_entry && clock_s_ - s.inside_since_s >= t.dwell_ms * 1e-3 - 1e-9) {
      s.hit_this_entry = true;
      events.push_back(event(TargetEventKind::Hit, static_cast<int>(i), in));
      if (in_trial && !trial_hit_) {
        trial_hit_ = true;
        time_to_hit_ = clock_s_ - trial_start_s_;
      }
    }
    if (in_trial) {
      score_sum_ += r.score;
      ++score_frames_;
      peak_ = std::max(peak_, r.score);
    }
  }
  if (state_ == SequenceState::Running && trial_target_ >= 0 &&
      (trial_hit_ || clock_s_ - trial_start_s_ >= set_.sequence->trial_s - 1e-9))
    endTrial(in, false, events);
}

}  // namespace emalive::core
