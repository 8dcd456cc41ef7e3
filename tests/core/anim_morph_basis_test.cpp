// core/anim/morph_basis: the streamed PCA basis of a deforming mesh reconstructs every frame
// within the bound (checked against the exact frames, independently of what it reports), needs
// more components for a tighter bound, reports honestly when its cap cannot meet the bound.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "server/core/anim/morph_basis.hpp"

namespace emalive::core::anim {
namespace {

using Eigen::Matrix3Xd;

// A synthetic "tongue" of V vertices over `frames` frames: 6 strong smooth modes (amplitudes of
// millimetres) plus 30 weaker ones decaying geometrically from 0.3 mm, and a constant offset, so
// the components needed grow as the bound shrinks. Normal offsets follow the same weights
// through other patterns (as a rig's do, approximately).
struct Synthetic {
  int vertices = 240;
  std::size_t frames = 400;
  int modes = 36;
  std::vector<Matrix3Xd> patterns = makePatterns(50 + 36);

  std::vector<Matrix3Xd> makePatterns(int count) const {
    std::vector<Matrix3Xd> p(std::size_t(count), Matrix3Xd(3, vertices));
    for (int j = 0; j < count; ++j)
      for (int i = 0; i < vertices; ++i)
        for (int k = 0; k < 3; ++k) p[std::size_t(j)](k, i) = std::cos(0.05 * (j + 1) * (i + 1) + 1.3 * k + 0.4 * j);
    return p;
  }

  double amplitude(int j) const { return j < 6 ? 5.0 / (1 + j) : 0.3 * std::pow(0.7, j - 6); }
  double weight(int j, std::size_t f) const {
    return amplitude(j) * std::sin(0.013 * (j + 1) * static_cast<double>(f) + 0.7 * j);
  }
  void frame(std::size_t f, Matrix3Xd& dp, Matrix3Xd& dn) const {
    dp.setConstant(0.5);  // the mean's share
    dn.setZero();
    for (int j = 0; j < modes; ++j) {
      const double w = weight(j, f);
      dp += w * patterns[std::size_t(j)];
      dn += 0.01 * w * patterns[std::size_t(j + 50)];
    }
  }
  MorphBasis fit(const MorphBasisOptions& o) const {
    return fitMorphBasis(frames, static_cast<std::size_t>(vertices),
                         [this](std::size_t f, Matrix3Xd& dp, Matrix3Xd& dn) { frame(f, dp, dn); }, o);
  }
};

// The worst vertex position error (and normal error) of the basis over all frames, recomputed
// from the exact frames.
struct Errors {
  double position = 0, normal = 0;
};
Errors reconstructionErrors(const Synthetic& s, const MorphBasis& b) {
  Errors e;
  Matrix3Xd dp(3, s.vertices), dn(3, s.vertices);
  for (std::size_t f = 0; f < s.frames; ++f) {
    s.frame(f, dp, dn);
    Matrix3Xd p = b.mean_positions, n = b.mean_normals;
    for (int k = 0; k < b.components(); ++k) {
      p += b.weights(Eigen::Index(f), k) * b.positions[std::size_t(k)];
      n += b.weights(Eigen::Index(f), k) * b.normals[std::size_t(k)];
    }
    e.position = std::max(e.position, (p - dp).colwise().norm().maxCoeff());
    e.normal = std::max(e.normal, (n - dn).colwise().norm().maxCoeff());
  }
  return e;
}

TEST(MorphBasis, ReconstructsEveryFrameWithinTheBound) {
  const Synthetic s;
  MorphBasisOptions o;
  o.max_error = 0.05;
  const MorphBasis b = s.fit(o);
  ASSERT_TRUE(b.meets_bound);
  EXPECT_GT(b.components(), 6);  // the strong modes alone miss 0.05 mm
  EXPECT_LT(b.components(), s.modes);
  EXPECT_EQ(b.weights.rows(), Eigen::Index(s.frames));
  EXPECT_EQ(b.weights.cols(), b.components());
  EXPECT_EQ(b.passes, 3);
  const Errors e = reconstructionErrors(s, b);
  EXPECT_LE(e.position, 0.05);
  EXPECT_NEAR(e.position, b.max_error, 1e-9);  // what it reports is what it does
  // One component fewer misses the bound: K is the smallest that meets it.
  ASSERT_GT(b.max_error_by_components.size(), std::size_t(b.components()));
  EXPECT_GT(b.max_error_by_components[std::size_t(b.components() - 1)], 0.05);
  // The normal offsets are linear in the same weights: their least-squares fit nearly exact.
  EXPECT_LT(e.normal, 0.01 * 0.05 * 36);
  // Orthonormal position components.
  for (int a = 0; a < b.components(); ++a)
    for (int c = 0; c < b.components(); ++c)
      EXPECT_NEAR((b.positions[std::size_t(a)].array() * b.positions[std::size_t(c)].array()).sum(), a == c ? 1.0 : 0.0, 1e-9);
}

TEST(MorphBasis, WidensItsSketchWhenTheFirstMissesTheBound) {
  // 48 modes and a tight bound: more components than the first sketch (32 + 10) holds.
  Synthetic s;
  s.modes = 48;
  s.patterns = s.makePatterns(50 + 48);
  MorphBasisOptions o;
  o.max_error = 1e-6;
  const MorphBasis b = s.fit(o);
  ASSERT_TRUE(b.meets_bound);
  EXPECT_GT(b.components(), 42);
  EXPECT_LE(b.components(), 48);
  EXPECT_EQ(b.passes, 6);  // narrow try, then the full width
  EXPECT_LE(reconstructionErrors(s, b).position, 1e-6);
}

TEST(MorphBasis, NeedsMoreComponentsForATighterBound) {
  const Synthetic s;
  MorphBasisOptions loose, tight;
  loose.max_error = 0.2;
  tight.max_error = 0.01;
  const MorphBasis a = s.fit(loose), b = s.fit(tight);
  ASSERT_TRUE(a.meets_bound);
  ASSERT_TRUE(b.meets_bound);
  EXPECT_LT(a.components(), b.components());
  EXPECT_LE(reconstructionErrors(s, a).position, 0.2);
  EXPECT_LE(reconstructionErrors(s, b).position, 0.01);
}

TEST(MorphBasis, ExactlyLowRankFramesNeedNoMoreComponentsThanTheirRank) {
  Synthetic s;
  s.modes = 4;
  const MorphBasis b = s.fit({});
  EXPECT_LE(b.components(), 4);
  EXPECT_LT(reconstructionErrors(s, b).position, 1e-9 + b.max_error);
  EXPECT_LT(b.max_error, 1e-8);
  // A single frame is its mean: no components at all.
  Synthetic one;
  one.frames = 1;
  const MorphBasis c = one.fit({});
  EXPECT_EQ(c.components(), 0);
  EXPECT_LT(reconstructionErrors(one, c).position, 1e-12);
}

TEST(MorphBasis, ACapBelowTheBoundIsReportedNotHidden) {
  const Synthetic s;
  MorphBasisOptions o;
  o.max_error = 0.001;
  o.max_components = 3;
  const MorphBasis b = s.fit(o);
  EXPECT_FALSE(b.meets_bound);
  EXPECT_EQ(b.components(), 3);
  EXPECT_EQ(b.power_iterations, 0);  // far from the bound: no subspace iteration would close it
  EXPECT_EQ(b.passes, 3);           // sketch, project, evaluate
  EXPECT_GT(b.max_error, 0.001);
  EXPECT_NEAR(reconstructionErrors(s, b).position, b.max_error, 1e-9);
  // Allowed to try: one subspace iteration (power, project, evaluate), still reported honestly.
  o.max_power_iterations = 1;
  o.power_iteration_gap = 1e9;
  const MorphBasis c = s.fit(o);
  EXPECT_FALSE(c.meets_bound);
  EXPECT_EQ(c.power_iterations, 1);
  EXPECT_EQ(c.passes, 3 + 3);
  EXPECT_NEAR(reconstructionErrors(s, c).position, c.max_error, 1e-9);
  EXPECT_LE(c.max_error, b.max_error * 1.01);
}

TEST(MorphBasis, IsDeterministicForASeed) {
  const Synthetic s;
  const MorphBasis a = s.fit({}), b = s.fit({});
  ASSERT_EQ(a.components(), b.components());
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.max_error, b.max_error);
}

TEST(MorphBasis, RejectsBadOptionsAndInconsistentFrames) {
  const Synthetic s;
  MorphBasisOptions o;
  o.max_error = 0;
  EXPECT_NE(o.validate(), "");
  EXPECT_THROW(s.fit(o), std::invalid_argument);
  o = {};
  o.max_components = 0;
  EXPECT_THROW(s.fit(o), std::invalid_argument);
  o = {};
  o.power_iteration_gap = 0.5;
  EXPECT_THROW(s.fit(o), std::invalid_argument);
  EXPECT_THROW(fitMorphBasis(0, 10, [](std::size_t, Matrix3Xd&, Matrix3Xd&) {}), std::invalid_argument);
  // A source that hands back another vertex count.
  try {
    fitMorphBasis(3, 10, [](std::size_t, Matrix3Xd& dp, Matrix3Xd& dn) {
      dp = Matrix3Xd::Zero(3, 9);
      dn = Matrix3Xd::Zero(3, 9);
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace emalive::core::anim
