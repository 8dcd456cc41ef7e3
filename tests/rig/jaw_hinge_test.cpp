#include "server/core/rig/bind_pose.hpp"
#include "server/core/rig/jaw_hinge.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace emalive::core::rig;

namespace {
std::vector<Eigen::Vector3d> arc(const JawHinge& h, const Eigen::Vector3d& start, double deg,
                                 int n, double noise_mm, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise_mm);
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < n; ++i) {
    const double a = deg * M_PI / 180.0 * i / (n - 1);
    path.push_back(h.transform(a) * start + Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return path;
}
}  // namespace

TEST(JawHinge, FitsPivotAndAxisOfAnExactArc) {
  JawHinge truth;
  truth.pivot_mm = {-85.0, 2.0, -12.0};
  truth.axis = Eigen::Vector3d(0.05, 1.0, -0.03).normalized();
  const auto path = arc(truth, {-3.0, 1.0, -4.0}, 20.0, 40, 0.0, 1);
  const JawHingeFit fit = fitJawHinge(path);
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_LT(fit.rms_mm, 1e-9);
  EXPECT_NEAR(fit.arc_deg, 20.0, 1e-6);
  EXPECT_LT((fit.hinge.axis - truth.axis).norm(), 1e-9);
  // The pivot is determined up to sliding along the axis; compare in the arc's plane.
  const Eigen::Vector3d d = fit.hinge.pivot_mm - truth.pivot_mm;
  EXPECT_LT((d - d.dot(truth.axis) * truth.axis).norm(), 1e-6);
}

TEST(JawHinge, NoisyArcStillTracksTheIncisorPath) {
  JawHinge truth;
  truth.pivot_mm = {-90.0, 0.0, -5.0};
  const Eigen::Vector3d start(-2.0, 0.0, -6.0);
  const auto path = arc(truth, start, 25.0, 400, 0.2, 2);
  const JawHingeFit fit = fitJawHinge(path);
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_NEAR(fit.rms_mm, 0.2, 0.05);  // the in-plane radial part of the noise
  // The pivot along the arc's normal direction is the least determined coordinate; what must hold
  // is that the fitted hinge reproduces the true incisor path from its angles.
  const Eigen::Vector3d d = fit.hinge.pivot_mm - truth.pivot_mm;
  EXPECT_LT(std::hypot(d.x(), d.z()), 5.0);
  for (double deg = 0.0; deg <= 25.0; deg += 2.5) {
    const Eigen::Vector3d p = truth.transform(deg * M_PI / 180.0) * start;
    const Eigen::Vector3d q = fit.hinge.transform(fit.hinge.angleRad(start, p)) * start;
    EXPECT_LT((p - q).norm(), 0.3) << deg;
  }
}

TEST(JawHinge, SignedAngleAndRigidTransform) {
  JawHinge h;
  h.pivot_mm = {-80.0, 0.0, 0.0};
  const Eigen::Vector3d bind(0.0, 0.0, -5.0);
  const Eigen::Vector3d open = h.transform(0.2) * bind;
  EXPECT_NEAR(h.angleRad(bind, open), 0.2, 1e-12);
  EXPECT_NEAR(h.angleRad(open, bind), -0.2, 1e-12);
  // Rotating about +y (left) by a positive angle moves the incisor (in front of the pivot) down.
  EXPECT_LT(open.z(), bind.z());
  EXPECT_NEAR((open - h.pivot_mm).norm(), (bind - h.pivot_mm).norm(), 1e-12);
}

TEST(JawHinge, StraightOrTinyPathsAreRefused) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.push_back({double(i), 0.0, double(i)});
  EXPECT_FALSE(fitJawHinge(line).ok);
  JawHinge h;
  h.pivot_mm = {-80, 0, 0};
  const JawHingeFit tiny = fitJawHinge(arc(h, {0, 0, -5}, 1.0, 20, 0.0, 3));
  EXPECT_FALSE(tiny.ok);
  EXPECT_NE(tiny.message.find("deg"), std::string::npos);
  EXPECT_FALSE(fitJawHinge({{0, 0, 0}, {1, 0, 0}}).ok);
}

TEST(BindPose, MedianOfTheFirstSamplesIgnoresOutliersAndNaN) {
  std::vector<Eigen::Matrix3Xd> frames;
  for (int i = 0; i < 7; ++i) {
    Eigen::Matrix3Xd f(3, 2);
    f << 1.0 + 0.01 * i, 5, 2, 6, 3, 7;
    frames.push_back(f);
  }
  frames[2](0, 0) = 1000.0;  // outlier
  frames[4](1, 1) = std::nan("");
  const Eigen::Matrix3Xd m = medianBindPose(frames, 5);
  // x of coil 0 over frames 0..4: 1.00 1.01 1000 1.03 1.04 → median 1.03.
  EXPECT_DOUBLE_EQ(m(0, 0), 1.03);
  EXPECT_DOUBLE_EQ(m(1, 1), 6.0);
  const Eigen::Matrix3Xd even = medianBindPose(frames, 4);  // 1.00 1.01 1000 1.03 → 1.02
  EXPECT_DOUBLE_EQ(even(0, 0), 0.5 * (1.01 + 1.03));
}
