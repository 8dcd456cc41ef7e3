// The occlusal-plane head frame from a (simulated) bite-plate recording.
#include "server/core/solve/biteplate_frame.hpp"

#include <gtest/gtest.h>

#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/head_tracker.hpp"

namespace emalive::core {
namespace {

SimOptions plate(std::uint64_t seed) {
  SimOptions o;
  o.seed = seed;
  o.noise_digits = 0;
  o.kind = SweepKind::BitePlate;
  o.head_drift_scale = 2.0;
  return o;
}

HeadFrame frameFromSweep(SessionSimulator& sim, int samples, BitePlateOrigin origin = BitePlateOrigin::Front) {
  BitePlateAccumulator acc(sim.outputLayout(), bitePlateChannelsFromLayout(sim.outputLayout()), origin);
  for (int i = 0; i < samples; ++i) EXPECT_TRUE(acc.add(sim.next().poses));
  std::string why;
  auto f = acc.finish(&why);
  EXPECT_TRUE(f) << why;
  EXPECT_LT(acc.quality().plate_spread_mm, 1e-9);
  EXPECT_NEAR(acc.quality().plate_width_mm, 40.0, 1e-9);
  EXPECT_NEAR(acc.quality().plate_length_mm, 40.0, 1e-9);
  return *f;
}

TEST(BitePlate, PutsThePlateSensorsAtTheirPlateCoordinates) {
  SessionSimulator sim(mngu0Layout(), plate(3));
  const HeadFrame f = frameFromSweep(sim, 2000);
  EXPECT_EQ(f.definition, "biteplate");
  ASSERT_EQ(f.landmarks_mm.size(), 3u);
  EXPECT_LT((f.landmarks_mm[0].second - BitePlateShape::front()).norm(), 1e-9);
  EXPECT_LT((f.landmarks_mm[1].second - BitePlateShape::backLeft()).norm(), 1e-9);
  EXPECT_LT((f.landmarks_mm[2].second - BitePlateShape::backRight()).norm(), 1e-9);
}

TEST(BitePlate, ExpressesTheReferenceCoilsInTheOcclusalFrame) {
  SessionSimulator sim(mngu0Layout(), plate(4));
  const HeadFrame f = frameFromSweep(sim, 1500);
  // Truth: reference coil poses in the plate frame = T_plate_head * (rest head-frame pose).
  const Eigen::Isometry3d T_plate_autokal =
      sim.vocalTract().bitePlate().T_head_plate.inverse() * sim.restHeadPose().inverse();
  const SensorLayout& l = sim.outputLayout();
  ASSERT_EQ(f.references.size(), 4u);
  for (const auto& r : f.references) {
    EXPECT_LT((r.pos_mm - T_plate_autokal * l.channels[r.channel].rest_pos_mm).norm(), 1e-9) << r.name;
    EXPECT_LT((r.axis - T_plate_autokal.linear() * l.channels[r.channel].rest_axis).norm(), 1e-9) << r.name;
  }
}

TEST(BitePlate, ItsFrameMakesLaterSweepsReadInOcclusalCoordinates) {
  // Bite plate first, then a speech sweep with the same coils: the tongue tip in the occlusal
  // frame equals the truth carried through the known plate pose.
  SessionSimulator bp(mngu0Layout(), plate(5));
  const HeadTracker tracker(frameFromSweep(bp, 1000));
  SimOptions so = plate(6);
  so.kind = SweepKind::Speech;
  SessionSimulator speech(mngu0Layout(), so);
  const Eigen::Isometry3d T_plate_head = bp.vocalTract().bitePlate().T_head_plate.inverse();
  for (int i = 0; i < 1000; ++i) {
    const SimSample& s = speech.next();
    const HeadFit fit = tracker.fit(s.poses);
    ASSERT_TRUE(fit.ok);
    const Eigen::Vector3d truth = T_plate_head * (s.T_autokal_head.inverse() * s.poses[0].pos_mm);
    ASSERT_LT((HeadTracker::toHead(fit, s.poses[0]).pos_mm - truth).norm(), 1e-9);
  }
}

TEST(BitePlate, CanPutTheOriginAtTheUpperIncisors) {
  SessionSimulator sim(mngu0Layout(), plate(7));
  const HeadFrame f = frameFromSweep(sim, 500, BitePlateOrigin::UpperIncisor);
  EXPECT_EQ(f.origin, "ref_upper_incisor");
  for (const auto& r : f.references) {
    if (r.role == SensorRole::RefUpperIncisor) {
      EXPECT_LT(r.pos_mm.norm(), 1e-9);
    }
  }
}

TEST(BitePlate, SkipsSamplesWithMissingSensorsAndFailsWithoutAny) {
  const SensorLayout l = SessionSimulator(mngu0Layout(), plate(1)).outputLayout();
  BitePlateAccumulator acc(l, bitePlateChannelsFromLayout(l));
  std::vector<CoilPose> p(12, CoilPose::missing());
  EXPECT_FALSE(acc.add(p));
  std::string why;
  EXPECT_FALSE(acc.finish(&why));
  EXPECT_NE(why.find("no usable sample"), std::string::npos);
}

TEST(BitePlate, RejectsCollinearPlateSensors) {
  SensorLayout l = SessionSimulator(mngu0Layout(), plate(1)).outputLayout();
  std::vector<CoilPose> p = restPoses(l);
  p[0].pos_mm = {10, 0, 0};
  p[1].pos_mm = {0, 0, 0};
  p[2].pos_mm = {-10, 0, 0};
  BitePlateAccumulator acc(l, bitePlateChannelsFromLayout(l));
  EXPECT_TRUE(acc.add(p));
  std::string why;
  EXPECT_FALSE(acc.finish(&why));
  EXPECT_NE(why.find("degenerate"), std::string::npos);
}

}  // namespace
}  // namespace emalive::core
