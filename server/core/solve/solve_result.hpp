#pragma once
// What the solver reports for one sensor in one sample.
#include <Eigen/Core>

namespace emalive::core {

// A 5-DOF sensor pose in the Autokal frame: position (mm) and unit coil axis.
struct SensorPose {
  Eigen::Vector3d p_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

// Per-sample outcome. Only Converged, Recovered and Uncertain carry a pose; Failed and
// MissingInput never do (their pose fields are NaN), so a wrong pose is never passed on as good.
enum class SolveStatus {
  Converged,     // the warm-started (or unambiguous cold-start) solution passed every check
  Recovered,     // the warm solution failed a check; a restart / global search found this one
  Uncertain,     // acceptable fit, but a near-equal solution exists far from it, or the pose is
                 // too poorly determined (position_sigma_mm above the limit)
  Failed,        // no solution with an acceptable rms
  MissingInput,  // non-finite, dead or saturated amplitudes; not solved
};

// Why an input was rejected (MissingInput).
enum class InputIssue { None, NonFinite, Dead, Saturated };

const char* statusName(SolveStatus status);
const char* inputIssueName(InputIssue issue);
inline bool hasPose(SolveStatus s) {
  return s == SolveStatus::Converged || s == SolveStatus::Recovered || s == SolveStatus::Uncertain;
}

// Ceres-style summary of one sample.
struct SolveSummary {
  SolveStatus status = SolveStatus::MissingInput;
  InputIssue input_issue = InputIssue::None;
  SensorPose pose;            // NaN unless hasPose(status)
  double rms = 0;             // TAPADM rms of the reported (or best rejected) fit; NaN if not solved
  int iterations = 0;         // LM iterations of all local solves in this sample
  bool global_search = false; // the global search ran for this sample
  double competitor_distance_mm = 0;  // Uncertain: distance to the near-equal alternative
  // Expected position error (mm, 1 sigma) for the configured noise level at the reported pose;
  // NaN when no pose.
  double position_sigma_mm = 0;
};

}  // namespace emalive::core
