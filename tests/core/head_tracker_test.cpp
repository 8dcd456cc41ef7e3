// Head tracking from reference coils: exact recovery of the simulated head motion (four coils,
// and the AG501 glasses' two coils with axes), reference residuals, drifting coils flagged,
// sensors in the head frame, the reference rule, HeadFrame JSON.
#include "server/core/solve/head_tracker.hpp"

#include <gtest/gtest.h>

#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/head_frame_json.hpp"

namespace emalive::core {
namespace {

SimOptions noiseFree(std::uint64_t seed) {
  SimOptions o;
  o.seed = seed;
  o.noise_digits = 0;
  o.head_drift_scale = 2.0;  // a larger drift makes the test stricter
  return o;
}

void expectRecoversTruth(const SensorLayout& layout, double tol) {
  SessionSimulator sim(layout, noiseFree(21));
  const HeadFrame frame = *headFrameFromLayout(layout);
  const HeadTracker tracker(frame);
  for (int i = 0; i < 200 * 30; ++i) {
    const SimSample& s = sim.next();
    const HeadFit f = tracker.fit(s.poses);
    ASSERT_TRUE(f.ok) << "sample " << i;
    ASSERT_LT((f.T_autokal_head.matrix() - s.T_autokal_head.matrix()).norm(), tol) << "sample " << i;
    ASSERT_LT(f.residual_mm, tol);
    ASSERT_EQ(f.flagged, 0u);
  }
}

TEST(HeadTracker, RecoversTheSimulatedHeadMotionFromFourReferenceCoils) {
  expectRecoversTruth(mngu0Layout(), 1e-9);
}

TEST(HeadTracker, RecoversTheSimulatedHeadMotionFromTwoGlassesCoilsWithAxes) {
  expectRecoversTruth(ag501GreekLayout(), 1e-9);
}

TEST(HeadTracker, TwoCoilsWithoutAxesCannotFixTheHead) {
  const SensorLayout layout = ag501GreekLayout();
  HeadFitOptions o;
  o.use_axes = false;
  const HeadTracker tracker(*headFrameFromLayout(layout), o);
  EXPECT_FALSE(tracker.fit(restPoses(layout)).ok);
}

TEST(HeadTracker, ExpressesHeadMountedSensorsIndependentlyOfHeadMotion) {
  // With the head drifting and without it, the head-frame tongue positions are the same.
  SimOptions still = noiseFree(5);
  still.head_drift_scale = 0;
  SessionSimulator a(mngu0Layout(), noiseFree(5)), b(mngu0Layout(), still);
  const HeadTracker tracker(*headFrameFromLayout(mngu0Layout()));
  for (int i = 0; i < 2000; ++i) {
    const SimSample& sa = a.next();
    const SimSample& sb = b.next();
    const HeadFit fa = tracker.fit(sa.poses), fb = tracker.fit(sb.poses);
    for (int c = 0; c < 10; ++c) {
      const CoilPose pa = HeadTracker::toHead(fa, sa.poses[c]), pb = HeadTracker::toHead(fb, sb.poses[c]);
      ASSERT_LT((pa.pos_mm - pb.pos_mm).norm(), 1e-9) << "channel " << c + 1;
      ASSERT_LT((pa.axis - pb.axis).norm(), 1e-9);
    }
  }
}

TEST(HeadTracker, FlagsADriftingReferenceCoilAndFitsWithoutIt) {
  const SensorLayout layout = mngu0Layout();
  SessionSimulator sim(layout, noiseFree(8));
  const HeadTracker tracker(*headFrameFromLayout(layout));
  const int nose = layout.findRole(SensorRole::RefNoseBridge);
  int k_nose = -1;
  for (std::size_t k = 0; k < tracker.frame().references.size(); ++k) {
    if (tracker.frame().references[k].channel == nose) k_nose = static_cast<int>(k);
  }
  ASSERT_GE(k_nose, 0);
  for (int i = 0; i < 1000; ++i) {
    SimSample s = sim.next();
    // The nose coil comes loose: it slides by up to 4 mm over the first half second.
    const double slide = std::min(4.0, i * 0.04);
    s.poses[nose].pos_mm += Eigen::Vector3d(0, 0.6, -0.8) * slide;
    const HeadFit f = tracker.fit(s.poses);
    ASSERT_TRUE(f.ok);
    if (slide > 2.0) {
      ASSERT_EQ(f.flagged, 1u << k_nose) << "sample " << i;
      ASSERT_EQ(f.used, 3);
      ASSERT_LT((f.T_autokal_head.matrix() - s.T_autokal_head.matrix()).norm(), 1e-9);
      ASSERT_NEAR(f.coil_residual_mm[k_nose], slide, 1e-6);
    }
    if (slide < 1.0) {
      ASSERT_EQ(f.flagged, 0u) << "sample " << i;
    }
  }
}

TEST(HeadTracker, FlagsBothGlassesCoilsWhenTheirDistanceChanges) {
  const SensorLayout layout = ag501GreekLayout();
  const HeadTracker tracker(*headFrameFromLayout(layout));
  std::vector<CoilPose> p = restPoses(layout);
  EXPECT_EQ(tracker.fit(p).flagged, 0u);
  p[0].pos_mm += Eigen::Vector3d(0, 3, 0);
  const HeadFit f = tracker.fit(p);
  EXPECT_TRUE(f.ok);
  EXPECT_EQ(f.flagged, 3u);
  EXPECT_GT(f.residual_mm, 1.0);
}

TEST(HeadTracker, MissingReferenceCoilsAreReportedAndTheOthersStillFit) {
  const SensorLayout layout = mngu0Layout();
  const HeadTracker tracker(*headFrameFromLayout(layout));
  std::vector<CoilPose> p = restPoses(layout);
  p[layout.findRole(SensorRole::RefLeftEar)] = CoilPose::missing();
  const HeadFit f = tracker.fit(p);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.used, 3);
  EXPECT_NE(f.missing, 0u);
  EXPECT_TRUE(f.T_autokal_head.isApprox(*headPoseFromReferences(layout, restPoses(layout)), 1e-12));
}

TEST(HeadFrameRule, FollowsTheDocumentedConvention) {
  const SensorLayout layout = mngu0Layout();
  const Eigen::Isometry3d T = *headPoseFromReferences(layout, restPoses(layout));
  const Eigen::Matrix3d R = T.linear();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  // Origin at the upper-incisor coil; y from the right ear to the left; x towards nose/incisor.
  EXPECT_LT((T.translation() - layout.channels[layout.findRole(SensorRole::RefUpperIncisor)].rest_pos_mm).norm(), 1e-12);
  EXPECT_GT(R.col(1).y(), 0.99);
  EXPECT_GT(R.col(0).x(), 0.99);
  EXPECT_GT(R.col(2).z(), 0.99);
  // The frame is built from the coils, so it moves with them.
  const HeadFrame f = *headFrameFromLayout(layout);
  for (const auto& r : f.references) {
    if (r.role == SensorRole::RefLeftEar) {
      EXPECT_GT(r.pos_mm.y(), 60.0);
    }
  }
}

TEST(HeadFrameJson, RoundTripsAndNamesBadKeys) {
  HeadFrame f = *headFrameFromLayout(mngu0Layout());
  f.landmarks_mm.emplace_back("biteplate_front", Eigen::Vector3d(1, 2, 3));
  const HeadFrame g = headFrameFromJson(headFrameToJson(f, R"({"note": 1})"), "mem");
  ASSERT_EQ(g.references.size(), f.references.size());
  for (std::size_t k = 0; k < f.references.size(); ++k) {
    EXPECT_EQ(g.references[k].channel, f.references[k].channel);
    EXPECT_EQ(g.references[k].role, f.references[k].role);
    EXPECT_LT((g.references[k].pos_mm - f.references[k].pos_mm).norm(), 1e-12);
    EXPECT_LT((g.references[k].axis - f.references[k].axis).norm(), 1e-12);
  }
  ASSERT_EQ(g.landmarks_mm.size(), 1u);
  EXPECT_EQ(g.origin, f.origin);
  auto err = [](const std::string& t) {
    try {
      headFrameFromJson(t, "hf.json");
    } catch (const LayoutError& e) {
      return std::string(e.what());
    }
    return std::string("(none)");
  };
  EXPECT_NE(err(R"({"format":"emalive-head-frame","references":[{"channel":0,"position_mm":[0,0,0],"axis":[0,0,1]}]})")
                .find("hf.json: references[0].channel"),
            std::string::npos);
  EXPECT_NE(err(R"({"format":"emalive-head-frame","references":[{"channel":1,"position_mm":[0,0],"axis":[0,0,1]}]})")
                .find("references[0].position_mm: expected an array of 3 numbers"),
            std::string::npos);
  EXPECT_NE(err(R"({"references":[]})").find("format"), std::string::npos);
}

}  // namespace
}  // namespace emalive::core
