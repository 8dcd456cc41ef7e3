#include "server/core/rig/arc_length_polyline.hpp"
#include "server/core/rig/spline_ik.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>

using namespace emalive::core::rig;

namespace {

// A tongue-like planar curve in the x-z plane.
NurbsCurve tongueCurve(double bend) {
  Eigen::Matrix3Xd p(3, 6);
  p << -60, -55, -45, -30, -18, -10,  //
      0, 0, 0, 0, 0, 0,               //
      -30, -8, 2 + bend, 4, -1 - bend, -6;
  return NurbsCurve(4, p, Eigen::VectorXd::Ones(6));
}

ArcLengthPolyline tessellate(const NurbsCurve& c, int resolution = 16) {
  ArcLengthPolyline pl;
  pl.reserve(c.pointCount(), resolution);
  pl.rebuild(c);
  return pl;
}

// Exact quarter circle of radius r about the origin in the x-z plane (rational quadratic).
NurbsCurve quarterCircle(double r) {
  Eigen::Matrix3Xd p = (Eigen::Matrix3d() << r, r, 0, 0, 0, 0, 0, r, r).finished();
  Eigen::VectorXd w = Eigen::Vector3d(1.0, std::sqrt(0.5), 1.0);
  return NurbsCurve(3, std::move(p), std::move(w));
}

double distanceToPolyline(const ArcLengthPolyline& pl, const Eigen::Vector3d& q) {
  double best = 1e300;
  for (int i = 0; i + 1 < pl.sampleCount(); ++i) {
    const Eigen::Vector3d a = pl.points().col(i), b = pl.points().col(i + 1);
    const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - q).norm());
  }
  return best;
}

}  // namespace

TEST(ArcLengthPolyline, UsesBlendersSampleCountAndMeasuresACircle) {
  const NurbsCurve c = quarterCircle(30.0);
  const ArcLengthPolyline pl = tessellate(c, 400);
  EXPECT_EQ(pl.sampleCount(), 400 * 2);
  EXPECT_NEAR(pl.length(), 30.0 * M_PI / 2, 1e-3);
  // The midpoint by arc length is at 45 degrees.
  const Eigen::Vector3d mid = pl.pointAtFraction(0.5);
  EXPECT_NEAR(std::atan2(mid.z(), mid.x()), M_PI / 4, 1e-4);
}

TEST(ShortestArc, MapsFromOntoToIncludingAntiparallel) {
  const Eigen::Vector3d a = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d b = Eigen::Vector3d(-2, 0.5, 1).normalized();
  const Eigen::Matrix3d r = shortestArc(a, b);
  EXPECT_LT((r * a - b).norm(), 1e-12);
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // The rotation axis is perpendicular to both: a vector normal to a and b is unchanged.
  const Eigen::Vector3d n = a.cross(b).normalized();
  EXPECT_LT((r * n - n).norm(), 1e-12);
  const Eigen::Matrix3d flip = shortestArc(a, -a);
  EXPECT_LT((flip * a + a).norm(), 1e-9);
  EXPECT_NEAR(flip.determinant(), 1.0, 1e-12);
}

class SplineIkModes : public ::testing::TestWithParam<StretchMode> {};

TEST_P(SplineIkModes, BindPoseReproducesTheRestChain) {
  const ArcLengthPolyline pl = tessellate(tongueCurve(0.0));
  ChainSettings s;
  s.bone_count = 7;
  s.stretch = GetParam();
  const SplineIkChain chain(evenJointsOnCurve(pl, 7), Eigen::Vector3d::UnitY(), s);
  std::vector<BonePose> pose(7);
  chain.solve(pl, pose.data());
  for (int i = 0; i < 7; ++i) {
    EXPECT_LT((pose[i].head - chain.rest()[i].head).norm(), 1e-9) << i;
    EXPECT_LT((pose[i].tail - chain.rest()[i].tail).norm(), 1e-9) << i;
    EXPECT_LT((pose[i].rotation - chain.rest()[i].rotation).norm(), 1e-9) << i;
    EXPECT_LT((pose[i].scale - Eigen::Vector3d::Ones()).norm(), 1e-9) << i;
  }
}

TEST_P(SplineIkModes, PosedAxesFollowTheBonesAndRollIsKept) {
  const ArcLengthPolyline rest = tessellate(tongueCurve(0.0));
  const ArcLengthPolyline bent = tessellate(tongueCurve(9.0));
  ChainSettings s;
  s.bone_count = 6;
  s.stretch = GetParam();
  const SplineIkChain chain(evenJointsOnCurve(rest, 6), Eigen::Vector3d::UnitY(), s);
  std::vector<BonePose> pose(6);
  chain.solve(bent, pose.data());
  for (int i = 0; i < 6; ++i) {
    const Eigen::Matrix3d& r = pose[i].rotation;
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-9);
    EXPECT_LT((r.col(1) - (pose[i].tail - pose[i].head).normalized()).norm(), 1e-9) << i;
    // A planar curve in x-z bends the chain about y only: the X (roll) axis stays lateral.
    EXPECT_LT((r.col(0) - chain.rest()[i].rotation.col(0)).norm(), 1e-9) << i;
    EXPECT_NEAR(pose[i].scale.y(), (pose[i].tail - pose[i].head).norm() / chain.restLength(i), 1e-12);
    if (i > 0) {
      EXPECT_LT((pose[i].head - pose[i - 1].tail).norm(), 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Both, SplineIkModes,
                         ::testing::Values(StretchMode::FitCurve, StretchMode::KeepLength));

TEST(SplineIk, FitCurveHeadsSitAtTheirArcLengthFractions) {
  // Rest chain along a straight line with unequal bones; pose it on an exact quarter circle.
  Eigen::Matrix3Xd joints(3, 5);
  joints << 0, 4, 10, 18, 20, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
  ChainSettings s;
  s.bone_count = 4;
  s.even_divisions = false;
  const SplineIkChain chain(joints, Eigen::Vector3d::UnitY(), s);
  const ArcLengthPolyline pl = tessellate(quarterCircle(50.0), 2000);
  std::vector<BonePose> pose(4);
  chain.solve(pl, pose.data());
  const double cumulative[] = {0, 4, 10, 18, 20};
  for (int i = 0; i < 4; ++i) {
    const double expected_angle = M_PI / 2 * cumulative[i] / 20.0;
    EXPECT_NEAR(std::atan2(pose[i].head.z(), pose[i].head.x()), expected_angle, 1e-5) << i;
    EXPECT_NEAR(pose[i].head.norm(), 50.0, 1e-3) << i;
    const double end_angle = M_PI / 2 * cumulative[i + 1] / 20.0;
    EXPECT_NEAR(std::atan2(pose[i].tail.z(), pose[i].tail.x()), end_angle, 1e-5) << i;
  }
  EXPECT_LT((pose[3].tail - Eigen::Vector3d(0, 0, 50)).norm(), 1e-9);
}

TEST(SplineIk, KeepLengthKeepsEveryBoneLengthAndTailsOnTheCurve) {
  const ArcLengthPolyline rest = tessellate(tongueCurve(0.0));
  const ArcLengthPolyline bent = tessellate(tongueCurve(12.0));
  ASSERT_GT(bent.length(), rest.length());  // the chain falls short of the curve end
  ChainSettings s;
  s.bone_count = 8;
  s.stretch = StretchMode::KeepLength;
  const SplineIkChain chain(evenJointsOnCurve(rest, 8), Eigen::Vector3d::UnitY(), s);
  std::vector<BonePose> pose(8);
  chain.solve(bent, pose.data());
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR((pose[i].tail - pose[i].head).norm(), chain.restLength(i), 1e-9) << i;
    EXPECT_LT(distanceToPolyline(bent, pose[i].tail), 1e-9) << i;
    EXPECT_NEAR(pose[i].scale.y(), 1.0, 1e-9);
  }
  EXPECT_LT((pose[0].head - bent.points().col(0)).norm(), 1e-12);
}

TEST(SplineIk, KeepLengthOverrunsAShortenedCurveAlongItsLastSegment) {
  Eigen::Matrix3Xd joints(3, 5);
  joints << 0, 10, 20, 30, 40, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;
  ChainSettings s;
  s.bone_count = 4;
  s.stretch = StretchMode::KeepLength;
  const SplineIkChain chain(joints, Eigen::Vector3d::UnitY(), s);
  Eigen::Matrix3Xd p(3, 2);
  p << 0, 25, 0, 0, 0, 0;  // a straight curve only 25 mm long
  const ArcLengthPolyline pl = tessellate(NurbsCurve(2, p, Eigen::VectorXd::Ones(2)), 4);
  std::vector<BonePose> pose(4);
  chain.solve(pl, pose.data());
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((pose[i].head - Eigen::Vector3d(10.0 * i, 0, 0)).norm(), 1e-9) << i;
    EXPECT_LT((pose[i].tail - Eigen::Vector3d(10.0 * (i + 1), 0, 0)).norm(), 1e-9) << i;
  }
}

TEST(SplineIk, KeepLengthBoneCrossingTheCurveEndTurnsOnlyByItsShareOnTheCurve) {
  // Blender's tail_blend_fac: a 10 mm bone on a straight 7.07 mm curve at 45° to it. Its
  // extrapolated tail lies at arc fraction 10 / 7.07 = 1.414, so only 1 / 1.414 of the bone is on
  // the curve and it turns by that share of 45°; the next bone starts past the end and follows.
  Eigen::Matrix3Xd joints(3, 3);
  joints << 0, 10, 20, 0, 0, 0, 0, 0, 0;
  ChainSettings s;
  s.bone_count = 2;
  s.stretch = StretchMode::KeepLength;
  const SplineIkChain chain(joints, Eigen::Vector3d::UnitY(), s);
  Eigen::Matrix3Xd p(3, 2);
  p << 0, 5, 0, 0, 0, 5;
  const ArcLengthPolyline pl = tessellate(NurbsCurve(2, p, Eigen::VectorXd::Ones(2)), 4);
  std::vector<BonePose> pose(2);
  chain.solve(pl, pose.data());
  const double angle = 0.25 * M_PI * (5.0 * std::sqrt(2.0) / 10.0);
  const Eigen::Vector3d dir(std::cos(angle), 0.0, std::sin(angle));
  EXPECT_LT((pose[0].tail - 10.0 * dir).norm(), 1e-9);
  EXPECT_LT((pose[1].head - 10.0 * dir).norm(), 1e-9);
  EXPECT_LT((pose[1].tail - 20.0 * dir).norm(), 1e-9);
  EXPECT_LT((pose[1].rotation.col(1) - dir).norm(), 1e-9);
}

TEST(SplineIk, CurveParameterJointsStayPutWhereTheCurveDoesNotMove) {
  // Pull only the tip control point forward: the first two spans of the cubic do not change.
  // Blender's arc-length fractions shift every joint towards the tip; joints at fixed curve
  // parameters stay where the curve itself stays.
  const NurbsCurve rest_curve = tongueCurve(0.0);
  const ArcLengthPolyline rest = tessellate(rest_curve);
  NurbsCurve pulled = rest_curve;
  pulled.setPosition(5, rest_curve.positions().col(5) + Eigen::Vector3d(10, 0, 0));
  const ArcLengthPolyline moved = tessellate(pulled);
  for (const bool by_parameter : {false, true}) {
    SCOPED_TRACE(by_parameter);
    ChainSettings s;
    s.bone_count = 8;
    s.curve_parameter_joints = by_parameter;
    SplineIkChain chain(evenJointsOnCurve(rest, 8), Eigen::Vector3d::UnitY(), s);
    chain.bindCurveParameters(rest);
    std::vector<BonePose> at_rest(8), pose(8);
    chain.solve(rest, at_rest.data());
    chain.solve(moved, pose.data());
    for (int i = 0; i < 8; ++i) EXPECT_LT((at_rest[i].head - chain.rest()[i].head).norm(), 1e-9) << i;
    // Joints 1-4 lie in the first two of three spans (u < 2), untouched by the tip point.
    for (int i = 1; i <= 4; ++i) {
      const double shift = (pose[i].head - at_rest[i].head).norm();
      if (by_parameter) EXPECT_LT(shift, 1e-9) << i;
      else EXPECT_GT(shift, 0.2) << i;
    }
    EXPECT_LT((pose[7].tail - moved.points().col(moved.sampleCount() - 1)).norm(), 1e-9);
  }
}

TEST(SplineIk, XzScaleModes) {
  Eigen::Matrix3Xd joints(3, 3);
  joints << 0, 10, 20, 0, 0, 0, 0, 0, 0;
  Eigen::Matrix3Xd p(3, 2);
  p << 0, 30, 0, 0, 0, 0;  // stretch by 1.5
  const ArcLengthPolyline pl = tessellate(NurbsCurve(2, p, Eigen::VectorXd::Ones(2)), 8);
  for (XzScaleMode m : {XzScaleMode::None, XzScaleMode::Original, XzScaleMode::Inverse,
                        XzScaleMode::VolumePreserving}) {
    ChainSettings s;
    s.bone_count = 2;
    s.xz_scale = m;
    const SplineIkChain chain(joints, Eigen::Vector3d::UnitY(), s);
    std::vector<BonePose> pose(2);
    chain.solve(pl, pose.data());
    const double sy = pose[0].scale.y();
    EXPECT_NEAR(sy, 1.5, 1e-12);
    const double expected = m == XzScaleMode::Inverse            ? 1.0 / 1.5
                            : m == XzScaleMode::VolumePreserving ? std::sqrt(1.0 / 1.5)
                                                                 : 1.0;
    EXPECT_NEAR(pose[0].scale.x(), expected, 1e-12) << xzScaleModeName(m);
    EXPECT_NEAR(pose[0].scale.z(), expected, 1e-12) << xzScaleModeName(m);
    if (m == XzScaleMode::VolumePreserving) {
      EXPECT_NEAR(pose[0].scale.prod(), 1.0, 1e-12);
    }
  }
}
