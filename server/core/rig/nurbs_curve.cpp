#include "server/core/rig/nurbs_curve.hpp"

#include "server/core/rig/rig_error.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace emalive::core::rig {

std::string NurbsCurve::validate(int order, const Eigen::Matrix3Xd& positions,
                                 const Eigen::VectorXd& weights) {
  if (order < 2 || order > kMaxOrder)
    return "curve order " + std::to_string(order) + " outside 2.." + std::to_string(kMaxOrder);
  if (positions.cols() < order)
    return "curve of order " + std::to_string(order) + " needs at least " +
           std::to_string(order) + " control points, got " + std::to_string(positions.cols());
  if (weights.size() != positions.cols())
    return "curve has " + std::to_string(positions.cols()) + " control points but " +
           std::to_string(weights.size()) + " weights";
  for (Eigen::Index i = 0; i < positions.cols(); ++i) {
    if (!positions.col(i).allFinite())
      return "curve control point " + std::to_string(i) + " is not finite";
    if (!(weights[i] > 0.0) || !std::isfinite(weights[i]))
      return "curve control point " + std::to_string(i) + " has weight " +
             std::to_string(weights[i]) + ", expected a finite value > 0";
  }
  return {};
}

NurbsCurve::NurbsCurve(int order, Eigen::Matrix3Xd positions, Eigen::VectorXd weights)
    : order_(order), positions_(std::move(positions)), weights_(std::move(weights)) {
  if (std::string m = validate(order_, positions_, weights_); !m.empty()) throw RigError(m);
}

double NurbsCurve::knot(int i) const {
  return std::clamp(static_cast<double>(i - order_ + 1), 0.0, uMax());
}

int NurbsCurve::findSpan(double u) const {
  const int n = pointCount();
  if (!(u > 0.0)) return order_ - 1;  // also catches NaN
  int s = order_ - 1 + static_cast<int>(std::floor(u));
  return std::min(s, n - 1);
}

void NurbsCurve::basisFunctions(double u, int span, double* out) const {
  double left[kMaxOrder];
  double right[kMaxOrder];
  out[0] = 1.0;
  for (int j = 1; j < order_; ++j) {
    left[j] = u - knot(span + 1 - j);
    right[j] = knot(span + j) - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denom = right[r + 1] + left[j - r];
      const double temp = denom != 0.0 ? out[r] / denom : 0.0;  // 0/0 := 0
      out[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    out[j] = saved;
  }
}

Eigen::Vector3d NurbsCurve::evaluate(double u) const {
  u = std::clamp(u, 0.0, uMax());
  const int span = findSpan(u);
  double n[kMaxOrder];
  basisFunctions(u, span, n);
  Eigen::Vector3d num = Eigen::Vector3d::Zero();
  double den = 0.0;
  for (int r = 0; r < order_; ++r) {
    const int i = span - order_ + 1 + r;
    const double nw = n[r] * weights_[i];
    num += nw * positions_.col(i);
    den += nw;
  }
  return num / den;
}

}  // namespace emalive::core::rig
