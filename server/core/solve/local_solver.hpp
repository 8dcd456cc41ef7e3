#pragma once
// One local damped least-squares solve: from a start pose to the nearest minimum of
// |A_model(p, o) - A_measured|^2 (Levenberg-Marquardt with the model's analytic Jacobian).
//
// The axis is a unit vector updated in its 2-D tangent plane and re-normalised after each step
// (a retraction), so no direction is special: nothing sticks at the poles the way phi/theta do.
// Fixed-size Eigen types only; no heap allocation, no I/O; safe to call from several threads.
#include <Eigen/Core>

#include "server/core/model/ag500_model.hpp"
#include "server/core/solve/solve_result.hpp"
#include "server/core/solve/solver_options.hpp"

namespace emalive::core {

// TAPADM's quality figure from the squared residual norm: rms = |e| * 2500 / sqrt(6).
double rmsFromCost(double cost);

struct LocalSolution {
  SensorPose pose;
  double cost = 0;         // |e|^2 at pose (normalised amplitude units)
  int iterations = 0;      // linear solves (= model + Jacobian evaluations after the first)
  bool converged = false;  // a step below the tolerances was taken or none could improve
  // J^T J at pose (J: 6x5, position mm and two axis tangent directions), for precision estimates.
  Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
};

// sqrt(trace of the position block of (J^T J)^-1) from LocalSolution::normal: the position
// standard deviation (mm) per unit amplitude noise. Infinite when singular.
double positionSigmaPerUnitNoise(const Eigen::Matrix<double, 5, 5>& normal);

class LocalSolver {
 public:
  LocalSolver(const Ag500Model& model, const SolverOptions& options);

  // Minimises from `start` with calibration factors cf (the model's per-transmitter factors,
  // polarity sign included). The returned axis has unit length.
  LocalSolution solve(const Vec6& measured, const Vec6& cf, const SensorPose& start) const;

  const Ag500Model& model() const { return model_; }

 private:
  Ag500Model model_;
  int max_iterations_;
  double step_tolerance_mm_;
  double step_tolerance_rad_;
  double initial_damping_;
};

}  // namespace emalive::core
