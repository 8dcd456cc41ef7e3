#pragma once
// A rational B-spline curve with endpoint-clamped uniform knots (Blender's "Endpoint" NURBS):
// knots t_i = clamp(i - k + 1, 0, n - k + 1) for n control points of order k, so the curve
// starts at the first and ends at the last control point. Evaluation is Cox–de Boor on the one
// non-zero span, allocation-free.
#include <Eigen/Core>

#include <string>

namespace emalive::core::rig {

class NurbsCurve {
 public:
  static constexpr int kMaxOrder = 8;

  NurbsCurve() = default;
  // positions: 3 × n in mm; weights: n positive values. Throws RigError when invalid
  // (order outside 2..kMaxOrder, fewer points than the order, weight <= 0, non-finite).
  NurbsCurve(int order, Eigen::Matrix3Xd positions, Eigen::VectorXd weights);
  // Message describing why these inputs are invalid; empty when valid.
  static std::string validate(int order, const Eigen::Matrix3Xd& positions,
                              const Eigen::VectorXd& weights);

  int order() const { return order_; }
  int pointCount() const { return static_cast<int>(positions_.cols()); }
  const Eigen::Matrix3Xd& positions() const { return positions_; }
  const Eigen::VectorXd& weights() const { return weights_; }
  // Moves control point i (weights stay); for the per-frame hook update.
  void setPosition(int i, const Eigen::Vector3d& p_mm) { positions_.col(i) = p_mm; }

  // Parameter domain [0, uMax], uMax = n - k + 1 (number of spans).
  double uMax() const { return static_cast<double>(pointCount() - order_ + 1); }
  double knot(int i) const;
  // Index s of the knot span [t_s, t_s+1) holding u (u = uMax maps to the last span).
  int findSpan(double u) const;
  // The k non-zero basis functions N_{s-k+1..s, k}(u) into out[0..k-1] (The NURBS Book A2.2).
  void basisFunctions(double u, int span, double* out) const;
  // C(u) = sum N_i w_i P_i / sum N_i w_i; u is clamped to the domain.
  Eigen::Vector3d evaluate(double u) const;

 private:
  int order_ = 0;
  Eigen::Matrix3Xd positions_;
  Eigen::VectorXd weights_;
};

}  // namespace emalive::core::rig
