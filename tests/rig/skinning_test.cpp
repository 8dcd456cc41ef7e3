#include "server/core/rig/skinning.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

using namespace emalive::core::rig;

namespace {

struct Fixture {
  Eigen::Matrix3Xf pos, nor;
  SkinWeights w;
};

Fixture randomMesh(int n, int bones, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  std::uniform_int_distribution<int> pick(0, bones - 1);
  std::uniform_int_distribution<int> used(1, kMaxInfluences);
  Fixture f;
  f.pos.resize(3, n);
  f.nor.resize(3, n);
  f.w.bones.resize(kMaxInfluences, n);
  f.w.weights.resize(kMaxInfluences, n);
  for (int v = 0; v < n; ++v) {
    f.pos.col(v) << u(rng), u(rng), u(rng);
    f.nor.col(v) = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    const int k_used = used(rng);
    float sum = 0.0f;
    for (int k = 0; k < kMaxInfluences; ++k) {
      f.w.bones(k, v) = pick(rng);
      f.w.weights(k, v) = k < k_used ? 0.1f + std::abs(u(rng)) : 0.0f;
      sum += f.w.weights(k, v);
    }
    f.w.weights.col(v) /= sum;
  }
  return f;
}

BonePose randomPose(std::mt19937& rng, bool with_scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BonePose b;
  b.head = 20.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  b.rotation = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized())
                   .toRotationMatrix();
  b.tail = b.head + 8.0 * b.rotation.col(1);
  if (with_scale) b.scale << 0.8 + 0.3 * u(rng), 1.2 + 0.3 * u(rng), 0.9 + 0.2 * u(rng);
  return b;
}

}  // namespace

TEST(SkinTransform, MapsRestBoneOntoPosedBone) {
  std::mt19937 rng(1);
  const BonePose rest = randomPose(rng, false);
  BonePose pose = randomPose(rng, true);
  pose.tail = pose.head + 8.0 * pose.scale.y() * pose.rotation.col(1);
  const auto t = skinTransform(rest, pose);
  EXPECT_LT((t.leftCols<3>() * rest.head + t.col(3) - pose.head).norm(), 1e-9);
  EXPECT_LT((t.leftCols<3>() * rest.tail + t.col(3) - pose.tail).norm(), 1e-9);
}

TEST(LinearBlendSkinner, MatchesTheNaiveReference) {
  std::mt19937 rng(7);
  const int bones = 9;
  const Fixture f = randomMesh(3000, bones, rng);
  std::vector<BonePose> rest(bones), pose(bones);
  std::vector<SkinMatrix> m(bones);
  for (int b = 0; b < bones; ++b) {
    rest[b] = randomPose(rng, false);
    pose[b] = randomPose(rng, true);
    m[b] = toSkinMatrix(skinTransform(rest[b], pose[b]));
  }
  LinearBlendSkinner lbs(f.pos, f.nor, f.w, bones);
  EXPECT_GT(lbs.clusterCount(), 1);
  Eigen::Matrix3Xf p(3, 3000), n(3, 3000), rp(3, 3000), rn(3, 3000);
  lbs.skin(m.data(), p, n);
  skinLinearNaive(f.pos, f.nor, f.w, m.data(), rp, rn);
  for (int v = 0; v < 3000; ++v) {
    EXPECT_LT((p.col(v) - rp.col(v)).norm(), 1e-3f) << v;
    EXPECT_LT((n.col(v) - rn.col(v)).norm(), 1e-4f) << v;
    EXPECT_NEAR(n.col(v).norm(), 1.0f, 1e-5f);
  }
}

TEST(LinearBlendSkinner, IdentityMatricesKeepTheRestMesh) {
  std::mt19937 rng(3);
  const Fixture f = randomMesh(500, 5, rng);
  std::vector<SkinMatrix> m(5, SkinMatrix{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}});
  LinearBlendSkinner lbs(f.pos, f.nor, f.w, 5);
  Eigen::Matrix3Xf p(3, 500), n(3, 500);
  lbs.skin(m.data(), p, n);
  EXPECT_LT((p - f.pos).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((n - f.nor).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(LinearBlendSkinner, NormalsStayPerpendicularToStretchedSurfaces) {
  // A plane z = x tilted at 45°, stretched 2× along x: the true normal is (−1, 0, 2)/√5.
  Eigen::Matrix3Xf pos(3, 4), nor(3, 4);
  pos << 0, 1, 0, 1, 0, 0, 1, 1, 0, 1, 0, 1;
  for (int v = 0; v < 4; ++v) nor.col(v) = Eigen::Vector3f(-1, 0, 1).normalized();
  SkinWeights w;
  w.bones.setZero(kMaxInfluences, 4);
  w.weights.setZero(kMaxInfluences, 4);
  w.weights.row(0).setOnes();
  SkinMatrix m{{2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};
  LinearBlendSkinner lbs(pos, nor, w, 1);
  Eigen::Matrix3Xf p(3, 4), n(3, 4);
  lbs.skin(&m, p, n);
  for (int v = 0; v < 4; ++v)
    EXPECT_LT((n.col(v) - Eigen::Vector3f(-1, 0, 2).normalized()).norm(), 1e-6f);
}

TEST(DualQuaternionSkinner, RigidMotionIsReproducedExactly) {
  std::mt19937 rng(11);
  const int bones = 6;
  const Fixture f = randomMesh(1000, bones, rng);
  std::vector<BonePose> rest(bones), pose(bones);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4.0, -7.0, 2.5);
  for (int b = 0; b < bones; ++b) {
    rest[b] = randomPose(rng, false);
    pose[b].head = r * rest[b].head + t;
    pose[b].tail = r * rest[b].tail + t;
    pose[b].rotation = r * rest[b].rotation;
  }
  DualQuaternionSkinner dqs(f.pos, f.nor, f.w, bones);
  Eigen::Matrix3Xf p(3, 1000), n(3, 1000);
  dqs.skin(rest.data(), pose.data(), p, n);
  for (int v = 0; v < 1000; ++v) {
    const Eigen::Vector3d expected = r * f.pos.col(v).cast<double>() + t;
    EXPECT_LT((p.col(v).cast<double>() - expected).norm(), 1e-4) << v;
    EXPECT_LT((n.col(v).cast<double>() - r * f.nor.col(v).cast<double>()).norm(), 1e-5) << v;
  }
}

TEST(DualQuaternionSkinner, SingleInfluenceEqualsTheBoneMatrixIncludingScale) {
  std::mt19937 rng(5);
  Fixture f = randomMesh(200, 1, rng);
  f.w.weights.setZero();
  f.w.weights.row(0).setOnes();
  f.w.bones.setZero();
  const BonePose rest = randomPose(rng, false), pose = randomPose(rng, true);
  DualQuaternionSkinner dqs(f.pos, f.nor, f.w, 1);
  Eigen::Matrix3Xf p(3, 200), n(3, 200), rp(3, 200), rn(3, 200);
  dqs.skin(&rest, &pose, p, n);
  const SkinMatrix m = toSkinMatrix(skinTransform(rest, pose));
  skinLinearNaive(f.pos, f.nor, f.w, &m, rp, rn);
  EXPECT_LT((p - rp).cwiseAbs().maxCoeff(), 1e-3f);
  EXPECT_LT((n - rn).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(DualQuaternionSkinner, BlendingTwoRotationsKeepsDistanceToTheJoint) {
  // Two bones meeting at the origin, one turned by 90° about z: LBS shrinks a vertex weighted
  // half-half towards the joint, DQS keeps its distance (no candy-wrapper collapse).
  std::vector<BonePose> rest(2), pose(2);
  rest[0].tail = {0, 10, 0};
  rest[1].head = {0, 0, 0};
  rest[1].tail = {0, 10, 0};
  pose = rest;
  pose[1].rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3Xf pos(3, 1), nor(3, 0);
  pos << 0, 10, 0;
  SkinWeights w;
  w.bones.resize(kMaxInfluences, 1);
  w.weights.resize(kMaxInfluences, 1);
  w.bones << 0, 1, 0, 0;
  w.weights << 0.5f, 0.5f, 0, 0;
  DualQuaternionSkinner dqs(pos, nor, w, 2);
  Eigen::Matrix3Xf p(3, 1), n(3, 0);
  dqs.skin(rest.data(), pose.data(), p, n);
  EXPECT_NEAR(p.col(0).norm(), 10.0f, 1e-4f);
  std::vector<SkinMatrix> m = {toSkinMatrix(skinTransform(rest[0], pose[0])),
                               toSkinMatrix(skinTransform(rest[1], pose[1]))};
  Eigen::Matrix3Xf lp(3, 1), ln(3, 0);
  skinLinearNaive(pos, nor, w, m.data(), lp, ln);
  EXPECT_LT(lp.col(0).norm(), 7.1f);
}
