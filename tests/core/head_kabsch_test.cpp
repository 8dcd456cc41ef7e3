// Weighted Kabsch over points and directions.
#include "server/core/solve/head_kabsch.hpp"

#include <gtest/gtest.h>

#include "server/core/sim/prng.hpp"

namespace emalive::core {
namespace {

Eigen::Isometry3d randomTransform(Prng& r) {
  Eigen::Vector3d axis(r.normal(), r.normal(), r.normal());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(r.uniform(-3.0, 3.0), axis.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(r.uniform(-50, 50), r.uniform(-50, 50), r.uniform(-50, 50));
  return T;
}

Eigen::Vector3d randomPoint(Prng& r) { return {r.uniform(-80, 80), r.uniform(-80, 80), r.uniform(-80, 80)}; }

TEST(WeightedKabsch, RecoversAKnownTransformFromFourPoints) {
  Prng r(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d T = randomTransform(r);
    KabschInput in;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d a = randomPoint(r);
      in.addPoint(a, T * a, r.uniform(0.5, 2.0));
    }
    const KabschResult k = weightedKabsch(in);
    ASSERT_TRUE(k.ok);
    EXPECT_LT((k.T_to_from.matrix() - T.matrix()).norm(), 1e-10);
    EXPECT_LT(k.rms_mm, 1e-10);
  }
}

TEST(WeightedKabsch, TwoPointsAndTheirAxesFixTheRoll) {
  Prng r(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d T = randomTransform(r);
    KabschInput in;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d a = randomPoint(r);
      const Eigen::Vector3d u = Eigen::Vector3d(r.normal(), r.normal(), r.normal()).normalized();
      in.addPoint(a, T * a, 1.0);
      in.addDirection(u, T.linear() * u, 2500.0);
    }
    const KabschResult k = weightedKabsch(in);
    ASSERT_TRUE(k.ok);
    EXPECT_LT((k.T_to_from.matrix() - T.matrix()).norm(), 1e-9);
  }
}

TEST(WeightedKabsch, TwoPointsAloneLeaveTheRollFreeAndSaySo) {
  KabschInput in;
  in.addPoint({0, 50, 0}, {0, 50, 0}, 1.0);
  in.addPoint({0, -50, 0}, {0, -50, 0}, 1.0);
  EXPECT_FALSE(weightedKabsch(in).ok);
  // Three collinear points are no better.
  in.addPoint({0, 0, 0}, {0, 0, 0}, 1.0);
  EXPECT_FALSE(weightedKabsch(in).ok);
  // One direction off the line fixes it.
  in.addDirection(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), 100.0);
  const KabschResult k = weightedKabsch(in);
  ASSERT_TRUE(k.ok);
  EXPECT_TRUE(k.T_to_from.isApprox(Eigen::Isometry3d::Identity(), 1e-12));
}

TEST(WeightedKabsch, NeverReturnsAReflection) {
  // Points mirrored in a plane: the best proper rotation, never det = -1.
  KabschInput in;
  const Eigen::Vector3d pts[4] = {{10, 0, 0}, {0, 10, 0}, {0, 0, 10}, {5, 5, 5}};
  for (const auto& p : pts) in.addPoint(p, Eigen::Vector3d(p.x(), p.y(), -p.z()), 1.0);
  const KabschResult k = weightedKabsch(in);
  ASSERT_TRUE(k.ok);
  EXPECT_NEAR(k.T_to_from.linear().determinant(), 1.0, 1e-12);
  EXPECT_GT(k.rms_mm, 1.0);
}

TEST(WeightedKabsch, ZeroWeightPointsDoNotPullTheFit) {
  Prng r(3);
  const Eigen::Isometry3d T = randomTransform(r);
  KabschInput in;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d a = randomPoint(r);
    in.addPoint(a, T * a, 1.0);
  }
  in.addPoint({1, 2, 3}, {100, 100, 100}, 0.0);
  const KabschResult k = weightedKabsch(in);
  ASSERT_TRUE(k.ok);
  EXPECT_LT((k.T_to_from.matrix() - T.matrix()).norm(), 1e-10);
}

TEST(WeightedKabsch, NoPointMeansNoTranslationAndNoResult) {
  KabschInput in;
  in.addDirection(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 1.0);
  in.addDirection(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), 1.0);
  EXPECT_FALSE(weightedKabsch(in).ok);
}

}  // namespace
}  // namespace emalive::core
