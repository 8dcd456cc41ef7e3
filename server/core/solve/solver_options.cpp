#include "server/core/solve/solver_options.hpp"

#include <cmath>

namespace emalive::core {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0; }
}  // namespace

std::string SolverOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!positive(step_tolerance_mm)) return "step_tolerance_mm must be > 0";
  if (!positive(step_tolerance_rad)) return "step_tolerance_rad must be > 0";
  if (!positive(initial_damping)) return "initial_damping must be > 0";
  if (!positive(sample_rate_hz)) return "sample_rate_hz must be > 0";
  if (!positive(rms_check)) return "rms_check must be > 0";
  if (!positive(rms_fail)) return "rms_fail must be > 0";
  if (!positive(rms_start) || rms_start > rms_fail) return "rms_start must be > 0 and <= rms_fail";
  if (rms_check > rms_fail) return "rms_check must be <= rms_fail";
  if (!positive(rms_check_floor) || rms_check_floor > rms_check) return "rms_check_floor must be in (0, rms_check]";
  if (!positive(rms_check_factor)) return "rms_check_factor must be > 0";
  if (!positive(noise_digits)) return "noise_digits must be > 0";
  if (!positive(max_position_sigma_mm)) return "max_position_sigma_mm must be > 0";
  if (!positive(check_position_sigma_mm) || check_position_sigma_mm > max_position_sigma_mm)
    return "check_position_sigma_mm must be in (0, max_position_sigma_mm]";
  if (!positive(max_speed_mm_per_s)) return "max_speed_mm_per_s must be > 0";
  if (!nonNegative(jump_margin_mm)) return "jump_margin_mm must be >= 0";
  if (!std::isfinite(rms_near_ratio) || rms_near_ratio < 1) return "rms_near_ratio must be >= 1";
  if (!nonNegative(rms_near_abs)) return "rms_near_abs must be >= 0";
  if (!positive(ambiguity_distance_mm)) return "ambiguity_distance_mm must be > 0";
  if (ambiguity_window < 0) return "ambiguity_window must be >= 0";
  if (max_gap_samples < 0) return "max_gap_samples must be >= 0";
  if (periodic_check_interval < 0) return "periodic_check_interval must be >= 0";
  if (search_backoff_after < 0) return "search_backoff_after must be >= 0";
  if (search_backoff_max_interval < 1) return "search_backoff_max_interval must be >= 1";
  if (!nonNegative(dead_amplitude)) return "dead_amplitude must be >= 0";
  if (!positive(saturation_amplitude) || saturation_amplitude <= dead_amplitude)
    return "saturation_amplitude must be > dead_amplitude";
  if (!positive(volume_radius_mm) || volume_radius_mm >= 330) return "volume_radius_mm must be in (0, 330)";
  if (!positive(grid_spacing_mm) || grid_spacing_mm > volume_radius_mm)
    return "grid_spacing_mm must be in (0, volume_radius_mm]";
  if (volume_radius_mm / grid_spacing_mm > 40) return "grid too fine: volume_radius_mm / grid_spacing_mm > 40";
  if (global_candidates < 1 || global_candidates > kMaxGlobalCandidates)
    return "global_candidates must be in [1, 16]";
  if (!nonNegative(probe_distance_mm)) return "probe_distance_mm must be >= 0";
  if (!positive(max_radius_mm) || max_radius_mm < volume_radius_mm) return "max_radius_mm must be >= volume_radius_mm";
  return {};
}

}  // namespace emalive::core
