#pragma once
// Robust losses for iteratively reweighted least squares (IRLS): the weight w(r) = rho'(r)/r of
// a residual r scaled by sigma. Tuning constants give 95 % efficiency on Gaussian residuals
// (Huber 1.345, Cauchy 2.385, Tukey 4.685, in units of sigma).
#include <optional>
#include <string>
#include <vector>

namespace emalive::core::registration {

enum class RobustLoss { LeastSquares, Huber, Cauchy, Tukey };

// "least_squares", "huber", "cauchy", "tukey".
const char* robustLossName(RobustLoss loss);
std::optional<RobustLoss> robustLossFromName(const std::string& name);

// IRLS weight in [0, 1] of residual r with scale sigma > 0.
double robustWeight(RobustLoss loss, double r, double sigma);

// Robust scale of residuals: 1.4826 * median(|r|) (the MAD about zero: ICP residuals are centred
// on the surface), at least `floor`. Empty input gives `floor`.
double robustScale(std::vector<double> residuals, double floor);

}  // namespace emalive::core::registration
