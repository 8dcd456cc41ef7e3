#include "server/core/rig/envelope.hpp"
#include "server/core/rig/rig_error.hpp"

#include <gtest/gtest.h>

using namespace emalive::core::rig;

TEST(EnvelopeFactor, InsideShellAndOutsideAsBlender) {
  const Eigen::Vector3d h(0, 0, 0), t(10, 0, 0);
  // Perpendicular region, radius lerped 2 → 4: at x = 5 the radius is 3.
  EXPECT_EQ(envelopeFactor({5, 2.9, 0}, h, t, 2, 4, 5), 1.0);
  EXPECT_NEAR(envelopeFactor({5, 5, 0}, h, t, 2, 4, 5), 1.0 - 4.0 / 25.0, 1e-12);
  EXPECT_EQ(envelopeFactor({5, 8.01, 0}, h, t, 2, 4, 5), 0.0);
  // Before the head: sphere about the head with the head radius.
  EXPECT_NEAR(envelopeFactor({-3, 0, 0}, h, t, 2, 4, 5), 1.0 - 1.0 / 25.0, 1e-12);
  // Past the tail: sphere about the tail with the tail radius.
  EXPECT_NEAR(envelopeFactor({16, 0, 0}, h, t, 2, 4, 5), 1.0 - 4.0 / 25.0, 1e-12);
  // No falloff distance: hard edge.
  EXPECT_EQ(envelopeFactor({5, 3.5, 0}, h, t, 2, 4, 0), 0.0);
}

namespace {
std::vector<BonePose> lineBones(int count, double length) {
  std::vector<BonePose> bones(count);
  for (int i = 0; i < count; ++i) {
    bones[i].head = {length * i, 0, 0};
    bones[i].tail = {length * (i + 1), 0, 0};
  }
  return bones;
}
}  // namespace

TEST(EnvelopeWeights, KeepTheTopInfluencesRenormalised) {
  const auto bones = lineBones(8, 5.0);
  std::vector<BoneEnvelope> env(8, BoneEnvelope{3.0, 3.0, 12.0, 1.0});
  Eigen::Matrix3Xf v(3, 50);
  for (int i = 0; i < 50; ++i) v.col(i) << 0.8f * i, 2.0f * std::sin(0.3f * i), 1.0f;
  const SkinWeights w = bakeEnvelopeWeights(v, bones, env, 4);
  for (int i = 0; i < 50; ++i) {
    float sum = 0.0f;
    for (int k = 0; k < kMaxInfluences; ++k) {
      EXPECT_GE(w.weights(k, i), 0.0f);
      if (k > 0) {
        EXPECT_LE(w.weights(k, i), w.weights(k - 1, i));  // sorted, descending
      }
      sum += w.weights(k, i);
    }
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
    // The strongest bone really is a maximum of the raw envelope factors.
    double best = 0.0;
    for (int b = 0; b < 8; ++b)
      best = std::max(best, envelopeFactor(v.col(i).cast<double>(), bones[b].head, bones[b].tail,
                                           3.0, 3.0, 12.0));
    const int b0 = w.bones(0, i);
    EXPECT_DOUBLE_EQ(envelopeFactor(v.col(i).cast<double>(), bones[b0].head, bones[b0].tail, 3.0,
                                    3.0, 12.0),
                     best);
  }
}

TEST(EnvelopeWeights, FewerInfluencesWhenAsked) {
  const auto bones = lineBones(4, 5.0);
  std::vector<BoneEnvelope> env(4, BoneEnvelope{4.0, 4.0, 20.0, 1.0});
  Eigen::Matrix3Xf v(3, 1);
  v << 10.0f, 1.0f, 0.0f;
  const SkinWeights w = bakeEnvelopeWeights(v, bones, env, 2);
  EXPECT_GT(w.weights(1, 0), 0.0f);
  EXPECT_EQ(w.weights(2, 0), 0.0f);
  EXPECT_EQ(w.weights(3, 0), 0.0f);
}

TEST(EnvelopeWeights, UncoveredVertexIsReportedByIndex) {
  const auto bones = lineBones(2, 5.0);
  std::vector<BoneEnvelope> env(2, BoneEnvelope{1.0, 1.0, 2.0, 1.0});
  Eigen::Matrix3Xf v(3, 3);
  v << 1, 2, 3, 0, 0, 40, 0, 0, 0;
  try {
    bakeEnvelopeWeights(v, bones, env);
    FAIL() << "expected RigError";
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 2 "), std::string::npos) << e.what();
  }
}

TEST(EnvelopeWeights, StayContinuousWhereTheKeptSetChanges) {
  // Wide envelopes: every point sees 6–8 bones, only 4 are kept, and which 4 changes along x.
  const auto bones = lineBones(8, 5.0);
  std::vector<BoneEnvelope> env(8, BoneEnvelope{1.0, 1.0, 30.0, 1.0});
  const int n = 2001;
  Eigen::Matrix3Xf v(3, n);
  for (int i = 0; i < n; ++i) v.col(i) << 0.02f * i, 12.0f, 0.0f;
  const SkinWeights w = bakeEnvelopeWeights(v, bones, env, 4);
  auto dense = [&](int i) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(8);
    for (int k = 0; k < kMaxInfluences; ++k) d[w.bones(k, i)] += w.weights(k, i);
    return d;
  };
  int set_changes = 0;
  for (int i = 1; i < n; ++i) {
    const Eigen::VectorXd a = dense(i - 1), b = dense(i);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.01) << "x = " << v(0, i);
    if (((a.array() > 0) != (b.array() > 0)).any()) ++set_changes;
  }
  EXPECT_GT(set_changes, 2);  // the test really crosses set changes
}
