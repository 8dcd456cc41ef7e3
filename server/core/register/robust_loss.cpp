#include "server/core/register/robust_loss.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core::registration {

const char* robustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::LeastSquares: return "least_squares";
    case RobustLoss::Huber: return "huber";
    case RobustLoss::Cauchy: return "cauchy";
    case RobustLoss::Tukey: return "tukey";
  }
  return "?";
}

std::optional<RobustLoss> robustLossFromName(const std::string& name) {
  for (RobustLoss l : {RobustLoss::LeastSquares, RobustLoss::Huber, RobustLoss::Cauchy, RobustLoss::Tukey})
    if (name == robustLossName(l)) return l;
  return std::nullopt;
}

double robustWeight(RobustLoss loss, double r, double sigma) {
  const double u = std::abs(r) / sigma;
  switch (loss) {
    case RobustLoss::LeastSquares: return 1.0;
    case RobustLoss::Huber: {
      constexpr double k = 1.345;
      return u <= k ? 1.0 : k / u;
    }
    case RobustLoss::Cauchy: {
      constexpr double c = 2.385;
      return 1.0 / (1.0 + (u / c) * (u / c));
    }
    case RobustLoss::Tukey: {
      constexpr double c = 4.685;
      if (u >= c) return 0.0;
      const double s = 1.0 - (u / c) * (u / c);
      return s * s;
    }
  }
  return 1.0;
}

double robustScale(std::vector<double> residuals, double floor) {
  if (residuals.empty()) return floor;
  for (double& r : residuals) r = std::abs(r);
  const auto mid = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
  std::nth_element(residuals.begin(), mid, residuals.end());
  return std::max(floor, 1.4826 * *mid);
}

}  // namespace emalive::core::registration
