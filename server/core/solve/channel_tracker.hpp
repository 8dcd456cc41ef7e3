#pragma once
// The per-channel tracker: solves one sensor sample after sample, keeping the track state
// (last good poses) between samples.
//
// Per sample:
//  1. Input check: non-finite, dead (all six ~0) or saturated amplitudes -> MissingInput.
//  2. Tracking: LM from the constant-velocity prediction of the last good poses. The result is
//     accepted as Converged when its rms is below the check threshold (a few times the track's
//     running rms level, at most rms_check), it lies inside the device volume, it moved no
//     faster than max_speed_mm_per_s and its position is well determined (position sigma).
//  3. Otherwise (and during an ambiguity window or a periodic check) a cross-check: the global
//     search plus a restart from the last good pose supply candidates. The lowest-rms one wins;
//     among near-equal ones the one continuous with the track. rms > rms_fail -> Failed; a
//     near-equal candidate far away, a switch away from a still-acceptable warm solution, or a
//     poorly determined position -> Uncertain; else
//     Converged (the warm solution passed after all) or Recovered.
//  4. No track (start, or max_gap_samples without a good pose): cold start by the global search;
//     a track starts only from rms <= rms_start. A channel whose cold starts keep failing backs
//     off: the search runs every 2nd, 4th, ... up to every search_backoff_max_interval-th
//     sample, the samples between fail without a search.
// Failed and MissingInput samples carry no pose. The output depends only on this channel's
// samples, so channels can be solved on any threads in any order with identical results.
#include <vector>

#include "server/core/solve/global_search.hpp"

namespace emalive::core {

class ChannelTracker {
 public:
  // `search` is shared (read-only) between trackers and must outlive this one. cf: the model's
  // per-transmitter factors of this channel (calibration factor x polarity sign).
  ChannelTracker(const GlobalSearch& search, const Ag500Model& model, const SolverOptions& options,
                 const Vec6& cf = Vec6::Ones());

  SolveSummary solve(const Vec6& amplitudes);
  // Forgets the track: the next sample is a cold start.
  void reset();

  const Vec6& calibration() const { return cf_; }

 private:
  struct Track {
    SensorPose pose;
    long sample = 0;
  };
  InputIssue checkInput(const Vec6& a) const;
  SensorPose prediction() const;
  bool plausibleMove(const SensorPose& pose) const;
  bool inVolume(const SensorPose& pose) const;
  SolveSummary crossCheck(const Vec6& a, const LocalSolution* warm, int iterations_so_far);
  // No track: the global search (crossCheck without a warm solution), or a failed sample without
  // one while backing off.
  SolveSummary coldStart(const Vec6& a, bool skip_search);
  void accept(const SensorPose& pose, double rms, bool continuous);
  double rmsThreshold() const;
  double positionSigma_mm(const LocalSolution& s) const;
  void noteMiss();

  const GlobalSearch& search_;
  LocalSolver local_;
  SolverOptions options_;
  Vec6 cf_;
  std::vector<float> scratch_;
  GlobalResult global_;  // reused scratch (fixed size)

  long sample_ = -1;  // index of the current sample
  bool tracking_ = false;
  Track last_, before_;  // last good pose, and the one before it
  bool have_before_ = false;
  int ambiguity_left_ = 0;
  long since_check_ = 0;
  double typical_rms_ = -1;  // running rms level of accepted poses; < 0 before the first
  // Search backoff without a track: failed cold starts in a row, the current interval between
  // searches (0: none yet) and the samples still to skip.
  int cold_failures_ = 0;
  int cold_interval_ = 0;
  int cold_wait_ = 0;
};

}  // namespace emalive::core
