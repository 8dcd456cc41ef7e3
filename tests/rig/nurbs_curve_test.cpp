#include "server/core/rig/nurbs_curve.hpp"
#include "server/core/rig/rig_error.hpp"

#include <gtest/gtest.h>

#include <functional>

using emalive::core::rig::NurbsCurve;

namespace {

// Cox–de Boor by its recursive definition (0/0 := 0), for comparison.
double coxDeBoor(const NurbsCurve& c, int i, int k, double u) {
  if (k == 1) {
    const double a = c.knot(i), b = c.knot(i + 1);
    // Right-closed last span so that u = uMax is inside the domain.
    if (u == c.uMax()) return (a < b && b == c.uMax()) ? 1.0 : 0.0;
    return (a <= u && u < b) ? 1.0 : 0.0;
  }
  double r = 0.0;
  const double d1 = c.knot(i + k - 1) - c.knot(i);
  const double d2 = c.knot(i + k) - c.knot(i + 1);
  if (d1 != 0.0) r += (u - c.knot(i)) / d1 * coxDeBoor(c, i, k - 1, u);
  if (d2 != 0.0) r += (c.knot(i + k) - u) / d2 * coxDeBoor(c, i + 1, k - 1, u);
  return r;
}

NurbsCurve makeCurve(int order, int n, bool rational) {
  Eigen::Matrix3Xd p(3, n);
  Eigen::VectorXd w(n);
  for (int i = 0; i < n; ++i) {
    p.col(i) << 10.0 * i, 3.0 * (i % 2), -2.0 * i * i;
    w[i] = rational ? 0.5 + 0.25 * i : 1.0;
  }
  return NurbsCurve(order, p, w);
}

}  // namespace

TEST(NurbsCurve, ClampedKnotsHaveOrderFoldEnds) {
  const NurbsCurve c = makeCurve(4, 7, false);
  // n + k = 11 knots: 0 0 0 0 1 2 3 4 4 4 4.
  const double expected[] = {0, 0, 0, 0, 1, 2, 3, 4, 4, 4, 4};
  for (int i = 0; i < 11; ++i) EXPECT_EQ(c.knot(i), expected[i]) << i;
  EXPECT_EQ(c.uMax(), 4.0);
}

TEST(NurbsCurve, CubicWithFourPointsIsTheBezierCurve) {
  const NurbsCurve c = makeCurve(4, 4, false);
  const auto& p = c.positions();
  // Hand-computed Bernstein weights at u = 0.5: 1/8 3/8 3/8 1/8; at u = 0.25: 27 27 9 1 / 64.
  const Eigen::Vector3d half = (p.col(0) + 3 * p.col(1) + 3 * p.col(2) + p.col(3)) / 8.0;
  const Eigen::Vector3d quarter = (27 * p.col(0) + 27 * p.col(1) + 9 * p.col(2) + p.col(3)) / 64.0;
  EXPECT_LT((c.evaluate(0.5) - half).norm(), 1e-12);
  EXPECT_LT((c.evaluate(0.25) - quarter).norm(), 1e-12);
}

TEST(NurbsCurve, ClampedEndsInterpolateFirstAndLastPoints) {
  for (int order = 2; order <= 5; ++order) {
    const NurbsCurve c = makeCurve(order, 7, true);
    EXPECT_LT((c.evaluate(0.0) - c.positions().col(0)).norm(), 1e-12) << order;
    EXPECT_LT((c.evaluate(c.uMax()) - c.positions().col(6)).norm(), 1e-12) << order;
  }
}

TEST(NurbsCurve, BasisIsAPartitionOfUnityAndMatchesTheRecursion) {
  for (int order = 2; order <= 5; ++order) {
    const NurbsCurve c = makeCurve(order, 8, false);
    for (double u = 0.0; u <= c.uMax(); u += 0.0625) {
      const int span = c.findSpan(u);
      double n[NurbsCurve::kMaxOrder];
      c.basisFunctions(u, span, n);
      double sum = 0.0;
      for (int r = 0; r < order; ++r) {
        EXPECT_GE(n[r], -1e-15);
        sum += n[r];
        EXPECT_NEAR(n[r], coxDeBoor(c, span - order + 1 + r, order, u), 1e-12)
            << "order " << order << " u " << u << " r " << r;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

TEST(NurbsCurve, RationalCurveIsTheWeightedAverage) {
  const NurbsCurve c = makeCurve(3, 5, true);
  for (double u = 0.1; u < c.uMax(); u += 0.37) {
    Eigen::Vector3d num = Eigen::Vector3d::Zero();
    double den = 0.0;
    for (int i = 0; i < 5; ++i) {
      const double b = coxDeBoor(c, i, 3, u) * c.weights()[i];
      num += b * c.positions().col(i);
      den += b;
    }
    EXPECT_LT((c.evaluate(u) - num / den).norm(), 1e-10) << u;
  }
}

TEST(NurbsCurve, RaisingOneWeightPullsTheCurveTowardsThatPoint) {
  Eigen::Matrix3Xd p(3, 5);
  p << 0, 10, 20, 30, 40, 0, 0, 0, 0, 0, 0, 10, 0, 10, 0;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
  const NurbsCurve plain(4, p, w);
  w[1] = 4.0;
  const NurbsCurve heavy(4, p, w);
  const double u = 0.6;
  EXPECT_LT((heavy.evaluate(u) - p.col(1)).norm(), (plain.evaluate(u) - p.col(1)).norm());
}

TEST(NurbsCurve, RejectsInvalidInput) {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, 3);
  EXPECT_THROW(NurbsCurve(4, p, Eigen::VectorXd::Ones(3)), emalive::core::rig::RigError);
  EXPECT_THROW(NurbsCurve(1, p, Eigen::VectorXd::Ones(3)), emalive::core::rig::RigError);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(3);
  w[1] = 0.0;
  EXPECT_NE(NurbsCurve::validate(3, p, w).find("weight"), std::string::npos);
}
