#include <gtest/gtest.h>

#include <cmath>

#include "server/core/register/robust_loss.hpp"
#include "server/core/register/surface_index.hpp"

namespace emalive::core::registration {
namespace {

TEST(RobustLoss, WeightsFollowTheirDefinitions) {
  for (RobustLoss l : {RobustLoss::Huber, RobustLoss::Cauchy, RobustLoss::Tukey}) {
    EXPECT_DOUBLE_EQ(robustWeight(l, 0.0, 1.0), 1.0) << robustLossName(l);
    // Weights fall with the residual, and only with |r| / sigma.
    EXPECT_GT(robustWeight(l, 1.0, 1.0), robustWeight(l, 3.0, 1.0)) << robustLossName(l);
    EXPECT_DOUBLE_EQ(robustWeight(l, 2.0, 2.0), robustWeight(l, -1.0, 1.0)) << robustLossName(l);
    EXPECT_EQ(robustLossFromName(robustLossName(l)), l);
  }
  EXPECT_DOUBLE_EQ(robustWeight(RobustLoss::Huber, 1.0, 1.0), 1.0);              // inside k = 1.345
  EXPECT_NEAR(robustWeight(RobustLoss::Huber, 2.69, 1.0), 0.5, 1e-12);            // k / u
  EXPECT_NEAR(robustWeight(RobustLoss::Cauchy, 2.385, 1.0), 0.5, 1e-12);          // 1 / (1 + 1)
  EXPECT_DOUBLE_EQ(robustWeight(RobustLoss::Tukey, 4.7, 1.0), 0.0);               // beyond c = 4.685
  EXPECT_NEAR(robustWeight(RobustLoss::Tukey, 4.685 / std::sqrt(2.0), 1.0), 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(robustWeight(RobustLoss::LeastSquares, 100.0, 1.0), 1.0);
  EXPECT_FALSE(robustLossFromName("gauss"));
}

TEST(RobustLoss, ScaleIsTheMadAboutZeroWithAFloor) {
  EXPECT_NEAR(robustScale({-1.0, 2.0, 0.5, 10.0, -3.0}, 0.0), 1.4826 * 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(robustScale({0.0, 0.0, 0.0}, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(robustScale({}, 0.2), 0.2);
}

TEST(SurfaceIndex, ClosestPointOnTriangleRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_TRUE(closestPointOnTriangle({0.5, 0.5, 3}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  EXPECT_TRUE(closestPointOnTriangle({-1, -1, 0}, a, b, c).isApprox(a));
  EXPECT_TRUE(closestPointOnTriangle({1, -2, 1}, a, b, c).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(closestPointOnTriangle({2, 2, 0}, a, b, c).isApprox(Eigen::Vector3d(1, 1, 0)));
}

TEST(SurfaceIndex, MatchesBruteForceOnAGrid) {
  // A wavy 20 x 20 grid: the index agrees with an exhaustive search over all triangles.
  const int n = 20;
  Eigen::Matrix3Xd v(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) v.col(i * n + j) << i, j, std::sin(0.5 * i) * std::cos(0.3 * j);
  Eigen::Matrix3Xi t(3, 2 * (n - 1) * (n - 1));
  int k = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int p = i * n + j;
      t.col(k++) << p, p + n, p + 1;
      t.col(k++) << p + 1, p + n, p + n + 1;
    }
  const SurfaceIndex index(v, t);
  ASSERT_EQ(index.triangleCount(), t.cols());
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d p(0.7 + 0.09 * q, 0.3 + 0.083 * q, 0.5 * std::sin(q));
    double best = 1e300;
    for (int f = 0; f < t.cols(); ++f)
      best = std::min(best, (closestPointOnTriangle(p, v.col(t(0, f)), v.col(t(1, f)), v.col(t(2, f))) - p).norm());
    EXPECT_NEAR(index.closest(p).distance_mm, best, 1e-12) << "query " << q;
  }
}

}  // namespace
}  // namespace emalive::core::registration
