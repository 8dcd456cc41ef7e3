#pragma once
// Options of the per-sensor pose solver (local Levenberg-Marquardt, the tracker's plausibility
// checks and the cold-start global search), Ceres style: a plain struct with defaults that suit the
// AG500, and validate() naming the first bad field.
//
// rms values use TAPADM's scale, rms = |e| * 2500 / sqrt(6) with e the amplitude residual
// (2500 ADC digits per normalised unit). One digit of white noise gives rms ~0.4 at the optimum;
// the real demo trial has a median rms ~4.6; failed fits have rms in the hundreds.
#include <string>

namespace emalive::core {

// Upper bound of SolverOptions::global_candidates (fixed-size candidate storage, no heap).
constexpr int kMaxGlobalCandidates = 16;

struct SolverOptions {
  // --- local Levenberg-Marquardt -------------------------------------------------------------
  int max_iterations = 50;            // per local solve
  double step_tolerance_mm = 1e-3;    // stop once a position step is below this ...
  double step_tolerance_rad = 1e-5;   // ... and the axis step below this (the step is applied;
                                      // convergence is quadratic, so the error left is far smaller)
  double initial_damping = 1e-9;      // mu relative to max diag(J^T J): near Gauss-Newton, so
                                      // weakly observable directions (condition numbers of 1e3+
                                      // near singular poses) are not damped away

  // --- tracking ------------------------------------------------------------------------------
  double sample_rate_hz = 200;        // sets the time between samples for the speed bound
  bool predict_constant_velocity = true;  // warm start from p + (p - p_prev), else from p
  // A warm solution is cross-checked by the global search when it moves faster than max_speed or
  // its rms exceeds clamp(rms_check_factor * typical, rms_check_floor, rms_check), typical being
  // the track's running rms level (so simulated data, rms ~0.4, and real data, rms ~5, are both
  // checked at a few times their own level).
  double rms_check = 15;
  double rms_check_floor = 2;
  double rms_check_factor = 4;
  // No pose with rms above this is passed on: the sample is failed.
  double rms_fail = 60;
  // A track only starts (cold start) from a solution with rms at most this.
  double rms_start = 30;
  double max_speed_mm_per_s = 1500;   // implausible jump bound
  double jump_margin_mm = 2;          // added to speed * elapsed time
  // Candidates whose rms is within rms_near_ratio * best + rms_near_abs count as near-equal:
  // among those the one continuous with the track wins.
  double rms_near_ratio = 1.3;
  double rms_near_abs = 0.3;
  // A near-equal candidate farther than this from the chosen one makes the sample Uncertain.
  double ambiguity_distance_mm = 3;
  // After an ambiguous sample the global search cross-checks this many following samples.
  int ambiguity_window = 20;
  // Drop the track (next sample is a cold start) after this many samples without a good pose.
  int max_gap_samples = 10;
  // Cross-check every n-th tracked sample with the global search anyway (0 = never).
  int periodic_check_interval = 0;
  // A channel that keeps failing without a track (unplugged coil, noise, garbage) backs off its
  // global searches: after search_backoff_after failed cold starts in a row the search runs only
  // every n-th sample, n doubling from 2 up to search_backoff_max_interval; the samples between
  // are failed without a search. A coil that returns is searched for again within
  // search_backoff_max_interval samples (0.32 s at 200 Hz). 0 = never back off. The first 50
  // failures (0.25 s at 200 Hz) are all searched: a coil that only settles at the start of a
  // sweep (the real demo trial's channel 1 fails its first 7 samples) loses no sample.
  int search_backoff_after = 50;
  int search_backoff_max_interval = 64;

  // Precision: the position standard deviation sigma_noise * sqrt(trace (J^T J)^-1_pos) at the
  // solution (sigma_noise = noise_digits / 2500). Above max_position_sigma_mm the pose is
  // reported Uncertain: near singular poses one digit of noise moves the minimum by millimetres.
  // Above check_position_sigma_mm a warm solution is cross-checked: poorly conditioned poses are
  // where neighbouring branches (a few mm apart, near-equal rms) meet.
  double noise_digits = 1;
  double max_position_sigma_mm = 1.0;
  double check_position_sigma_mm = 0.5;

  // --- input checks --------------------------------------------------------------------------
  double dead_amplitude = 1e-6;       // all six |A| below this: dead channel, missing input
  double saturation_amplitude = 13;   // any |A| at or above this: saturated, missing input

  // --- global search (cold start and cross-check) --------------------------------------------
  double volume_radius_mm = 220;      // the grid covers the ball of this radius about the centre
                                      // (speech sensors sit within ~150 mm; parked ones near 200)
  double grid_spacing_mm = 20;
  int global_candidates = 8;          // grid minima refined by LM
  double probe_distance_mm = 8;       // LM probes this far around the best minimum (0 = none)
  // Solutions farther than this from the centre are not accepted (outside the device volume).
  double max_radius_mm = 250;

  // Empty when every field is usable, else a message naming the first bad field.
  std::string validate() const;
};

}  // namespace emalive::core
