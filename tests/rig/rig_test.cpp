#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/rig_error.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace emalive::core::rig;

namespace {

struct DemoRig {
  assets::DemoAssets a = assets::makeDemoAssets();
  Rig rig{a.rig, a.tongue};
  Eigen::Matrix3Xd bindPose() const { return rig.bindPose(); }
};

DemoRig& demo() {
  static DemoRig d;
  return d;
}

}  // namespace

TEST(Rig, ReadsTheMngu0CoilsInHookOrderThenTheJaw) {
  const Rig& rig = demo().rig;
  EXPECT_EQ(rig.sensorNames(), (std::vector<std::string>{"T3", "T2", "T1", "jaw"}));
  EXPECT_EQ(rig.jawSlot(), 3);
  EXPECT_TRUE(rig.isBound());  // the description carries its bind pose
}

TEST(Rig, BindPoseReproducesTheRestMesh) {
  Rig rig = demo().rig;
  RigFrame f = rig.makeFrame();
  rig.evaluate(rig.bindPose(), f);
  EXPECT_LT((f.tongue_pos_mm - rig.tongueRest().positions_mm).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((f.tongue_normals - rig.tongueRest().normals).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_TRUE(f.T_head_mandible.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Rig, EqualCoilShiftWithoutJawMovesTheWholeTongueRigidly) {
  RigDescription d = demo().a.rig;
  d.curve.jaw_carried.clear();
  d.hooks.push_back({"T3", {0}, 1.0, FalloffShape::None, 0.0});
  d.hooks[0].strength = 1.0;  // every control point fully hooked
  Rig rig(d, demo().a.tongue);
  const Eigen::Vector3d shift(2.0, -1.0, 3.0);
  Eigen::Matrix3Xd c = rig.bindPose();
  for (int s = 0; s < 3; ++s) c.col(s) += shift;
  RigFrame f = rig.makeFrame();
  rig.evaluate(c, f);
  const Eigen::Matrix3Xf expected = rig.tongueRest().positions_mm.colwise() + shift.cast<float>();
  EXPECT_LT((f.tongue_pos_mm - expected).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(Rig, TipCoilDisplacementMovesTheTipMoreThanTheRoot) {
  Rig rig = demo().rig;
  Eigen::Matrix3Xd c = rig.bindPose();
  c.col(rig.sensorIndex("T1")) += Eigen::Vector3d(0.0, 0.0, 8.0);  // tip raised 8 mm
  RigFrame f = rig.makeFrame();
  rig.evaluate(c, f);
  const auto& rest = rig.tongueRest().positions_mm;
  int tip = 0, root = 0;
  for (int v = 0; v < rest.cols(); ++v) {
    if (rest(0, v) > rest(0, tip)) tip = v;
    if (rest(2, v) < rest(2, root)) root = v;
  }
  EXPECT_GT(f.tongue_pos_mm(2, tip) - rest(2, tip), 4.0f);
  EXPECT_LT(std::abs(f.tongue_pos_mm(2, root) - rest(2, root)), 0.5f);
  // Curve control points hooked to T1 moved by exactly the displacement (strength 1).
  EXPECT_LT((f.control_points_mm.col(5) - (demo().a.rig.curve.points_mm[5] + Eigen::Vector3d(0, 0, 8))).norm(), 1e-12);
}

TEST(Rig, JawAngleFollowsTheIncisorCoilAboutTheHinge) {
  Rig rig = demo().rig;
  Eigen::Matrix3Xd c = rig.bindPose();
  const JawHinge& h = rig.jawHinge();
  c.col(rig.jawSlot()) = h.transform(0.15) * Eigen::Vector3d(c.col(rig.jawSlot()));
  RigFrame f = rig.makeFrame();
  rig.evaluate(c, f);
  EXPECT_NEAR(f.jaw_angle_rad, 0.15, 1e-12);
  EXPECT_LT((f.T_head_mandible * Eigen::Vector3d(rig.bindPose().col(rig.jawSlot())) -
             c.col(rig.jawSlot())).norm(), 1e-9);
  // The jaw-carried root control point rides along.
  EXPECT_LT((f.control_points_mm.col(0) - f.T_head_mandible * demo().a.rig.curve.points_mm[0]).norm(),
            1e-9);
}

TEST(Rig, FitJawUsesTheFittedHingeOnlyWhenTheFitSucceeds) {
  Rig rig = demo().rig;
  JawHinge truth;
  truth.pivot_mm = {-88.0, 0.0, 15.0};
  std::vector<Eigen::Vector3d> path;
  const Eigen::Vector3d jaw0 = rig.bindPose().col(rig.jawSlot());
  for (int i = 0; i <= 30; ++i) path.push_back(truth.transform(0.01 * i) * jaw0);
  const JawHingeFit ok = rig.fitJaw(path);
  ASSERT_TRUE(ok.ok) << ok.message;
  EXPECT_LT((rig.jawHinge().pivot_mm - truth.pivot_mm).norm(), 1e-6);
  const JawHingeFit bad = rig.fitJaw({jaw0, jaw0, jaw0});
  EXPECT_FALSE(bad.ok);
  EXPECT_LT((rig.jawHinge().pivot_mm - truth.pivot_mm).norm(), 1e-6);  // unchanged
}

TEST(Rig, NonFiniteCoilHoldsItsLastPositionAndNamesMatchSlots) {
  Rig rig = demo().rig;
  Eigen::Matrix3Xd c = rig.bindPose();
  c.col(1) += Eigen::Vector3d(1.0, 0.0, 2.0);
  RigFrame a = rig.makeFrame(), b = rig.makeFrame(), byname = rig.makeFrame();
  rig.evaluate(c, a);
  Eigen::Matrix3Xd lost = c;
  lost.col(1).setConstant(std::nan(""));
  rig.evaluate(lost, b);
  EXPECT_EQ((a.tongue_pos_mm - b.tongue_pos_mm).cwiseAbs().maxCoeff(), 0.0f);
  std::map<std::string, Eigen::Vector3d> named;
  for (int s = 0; s < 4; ++s) named[rig.sensorNames()[s]] = c.col(s);
  rig.evaluate(named, byname);
  EXPECT_EQ((a.tongue_pos_mm - byname.tongue_pos_mm).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Rig, RebindMakesTheCurrentPoseTheRest) {
  Rig rig = demo().rig;
  Eigen::Matrix3Xd c = rig.bindPose();
  c.col(0) += Eigen::Vector3d(-3.0, 0.0, 4.0);
  c.col(2) += Eigen::Vector3d(1.0, 0.5, -2.0);
  RigFrame f = rig.makeFrame();
  rig.evaluate(c, f);
  EXPECT_GT((f.tongue_pos_mm - rig.tongueRest().positions_mm).cwiseAbs().maxCoeff(), 1.0f);
  rig.bind(c);
  rig.evaluate(c, f);
  EXPECT_LT((f.tongue_pos_mm - rig.tongueRest().positions_mm).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Rig, DualQuaternionSkinningAlsoReproducesRestAndFollowsTheTip) {
  RigDescription d = demo().a.rig;
  d.skinning = SkinningMethod::DualQuaternion;
  Rig dq(d, demo().a.tongue);
  Rig lbs = demo().rig;
  RigFrame fd = dq.makeFrame(), fl = lbs.makeFrame();
  dq.evaluate(dq.bindPose(), fd);
  EXPECT_LT((fd.tongue_pos_mm - dq.tongueRest().positions_mm).cwiseAbs().maxCoeff(), 1e-4f);
  Eigen::Matrix3Xd c = dq.bindPose();
  c.col(2) += Eigen::Vector3d(0.0, 0.0, 5.0);
  dq.evaluate(c, fd);
  lbs.evaluate(c, fl);
  // Same bones; the two skinning methods differ only where bones bend against each other.
  EXPECT_LT((fd.tongue_pos_mm - fl.tongue_pos_mm).colwise().norm().maxCoeff(), 2.0f);
}

TEST(Rig, BadDescriptionsAreRejectedNamingTheField) {
  RigDescription d = demo().a.rig;
  d.hooks[1].points = {9};
  try {
    Rig rig(d, demo().a.tongue);
    FAIL();
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("hooks[1].points[0]"), std::string::npos) << e.what();
  }
  d = demo().a.rig;
  d.envelope.falloff_mm = 1.0;  // envelopes too small for the tongue
  try {
    Rig rig(d, demo().a.tongue);
    FAIL();
  } catch (const RigError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex"), std::string::npos) << e.what();
  }
  d = demo().a.rig;
  d.hooks[0].falloff = FalloffShape::Smooth;
  EXPECT_NE(d.validate().find("hooks[0].radius_mm"), std::string::npos);
}

TEST(Rig, EveryChainModeReproducesTheRestMeshAtTheBindPose) {
  for (StretchMode stretch : {StretchMode::FitCurve, StretchMode::KeepLength})
    for (XzScaleMode xz : {XzScaleMode::None, XzScaleMode::Inverse, XzScaleMode::VolumePreserving}) {
      RigDescription d = demo().a.rig;
      d.chain.stretch = stretch;
      d.chain.xz_scale = xz;
      Rig rig(d, demo().a.tongue);
      RigFrame f = rig.makeFrame();
      rig.evaluate(rig.bindPose(), f);
      EXPECT_LT((f.tongue_pos_mm - rig.tongueRest().positions_mm).cwiseAbs().maxCoeff(), 1e-4f)
          << stretchModeName(stretch) << " " << xzScaleModeName(xz);
      // Moving the tip coil forward stretches the curve; KeepLength keeps every bone's length.
      Eigen::Matrix3Xd c = rig.bindPose();
      c.col(rig.sensorIndex("T1")) += Eigen::Vector3d(6.0, 0.0, 0.0);
      rig.evaluate(c, f);
      for (int b = 0; b < rig.chain().boneCount(); ++b) {
        const double len = (f.bones[b].tail - f.bones[b].head).norm();
        if (stretch == StretchMode::KeepLength) {
          EXPECT_NEAR(len, rig.chain().restLength(b), 1e-9);
        }
        EXPECT_NEAR(f.bones[b].scale.y(), len / rig.chain().restLength(b), 1e-12);
      }
    }
}
