// The simulator's bite-plate and palate-trace sweeps.
#include <gtest/gtest.h>

#include "server/core/sim/session_simulator.hpp"

namespace emalive::core {
namespace {

SimOptions kind(SweepKind k) {
  SimOptions o;
  o.seed = 17;
  o.noise_digits = 0;
  o.kind = k;
  return o;
}

TEST(BitePlateSweep, RenamesThePlateChannelsAndHoldsThePlateRigidWithTheHead) {
  SessionSimulator sim(mngu0Layout(), kind(SweepKind::BitePlate));
  const SensorLayout& out = sim.outputLayout();
  const int f = out.findRole(SensorRole::BitePlateFront), l = out.findRole(SensorRole::BitePlateLeft),
            r = out.findRole(SensorRole::BitePlateRight);
  EXPECT_EQ(f, 0);
  EXPECT_EQ(l, 1);
  EXPECT_EQ(r, 2);
  const Eigen::Isometry3d& P = sim.vocalTract().bitePlate().T_head_plate;
  double moved = 0;
  for (int i = 0; i < 2000; ++i) {
    const SimSample& s = sim.next();
    const Eigen::Isometry3d inv = s.T_autokal_head.inverse();
    ASSERT_LT((inv * s.poses[f].pos_mm - P * BitePlateShape::front()).norm(), 1e-9);
    ASSERT_LT((inv * s.poses[l].pos_mm - P * BitePlateShape::backLeft()).norm(), 1e-9);
    ASSERT_LT((inv * s.poses[r].pos_mm - P * BitePlateShape::backRight()).norm(), 1e-9);
    moved = std::max(moved, (s.poses[f].pos_mm - out.channels[f].rest_pos_mm).norm());
  }
  EXPECT_GT(moved, 0.5);  // the head (and so the plate) moves in the Autokal frame
}

TEST(PalateSweep, TracesThePalateFromFrontToBackWithBriefLossesOfContact) {
  SessionSimulator sim(mngu0Layout(), kind(SweepKind::PalateTrace));
  const int c = sim.traceChannel();
  EXPECT_EQ(c, 0);  // the tongue tip by default
  const PalateShape& pal = sim.vocalTract().palate();
  double xmin = 1e9, xmax = -1e9, below_max = 0;
  int contact = 0, n = 200 * 12;
  for (int i = 0; i < n; ++i) {
    const SimSample& s = sim.next();
    const Eigen::Vector3d p = s.T_autokal_head.inverse() * s.poses[c].pos_mm;
    xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
    const double below = pal.zAtX(p.x()) - p.z();
    ASSERT_GE(below, -1e-9) << "the sensor never goes through the palate";
    below_max = std::max(below_max, below);
    contact += below < 1e-9;
  }
  EXPECT_NEAR(xmax, pal.anchor_mm.x() - PalateShape::kStart_mm, 0.01);
  EXPECT_NEAR(xmin, pal.anchor_mm.x() - PalateShape::kEnd_mm, 0.01);
  EXPECT_GT(contact, n / 2);
  EXPECT_GT(below_max, 0.2);
}

}  // namespace
}  // namespace emalive::core
