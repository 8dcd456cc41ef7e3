#pragma once
// Cramer-Rao bound of the position: the smallest RMS position error (mm) any unbiased estimator
// can reach from six amplitudes with independent Gaussian noise of standard deviation sigma
// (normalised units; one ADC digit = 1/2500), at the true pose:
//   sqrt(trace of the position block of sigma^2 (J^T J)^-1),
// J the 6x5 Jacobian with respect to position and two axis tangent directions (the position block
// does not depend on how the axis is parametrised).
#include "server/core/model/ag500_model.hpp"
#include "server/core/solve/solve_result.hpp"

namespace emalive::core {

double positionCramerRaoBound_mm(const Ag500Model& model, const SensorPose& truth, double sigma,
                                 const Vec6& cf = Vec6::Ones());

}  // namespace emalive::core
