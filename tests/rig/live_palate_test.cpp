// LivePalateEstimator on simulated sessions (mngu0 layout) against the simulator's true palate.
#include "server/core/rig/live_palate.hpp"
#include "server/core/sim/session_simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

using namespace emalive::core;
using emalive::core::rig::LivePalateEstimator;
using emalive::core::rig::LivePalateOptions;
using emalive::core::rig::LivePalateSnapshot;

namespace {

// Head-frame positions of the tongue coils (tip, blade, dorsum) of one simulated sample.
Eigen::Matrix3Xd tongueCoilsHead(const SessionSimulator& sim, const SimSample& s) {
  const SensorLayout& l = sim.outputLayout();
  const Eigen::Isometry3d inv = s.T_autokal_head.inverse();
  Eigen::Matrix3Xd out(3, 0);
  for (int c = 0; c < l.channelCount(); ++c) {
    const SensorRole r = l.channels[c].role;
    if (r != SensorRole::TongueTip && r != SensorRole::TongueBlade && r != SensorRole::TongueDorsum) continue;
    out.conservativeResize(3, out.cols() + 1);
    out.col(out.cols() - 1) = inv * s.poses[c].pos_mm;
  }
  return out;
}

struct PalateRange {
  double x_lo, x_hi;  // x span of the simulated palate midline
};
PalateRange rangeOf(const PalateShape& p) {
  return {p.anchor_mm.x() - PalateShape::kEnd_mm, p.anchor_mm.x() - PalateShape::kStart_mm};
}

// The estimate is capped at the highest sample of its bin and the two neighbours, so it can
// exceed the palate at x by at most the palate's rise within 1.5 bins (1.5 mm).
double palateCapAt(const PalateShape& p, double x) {
  double top = -1e9;
  for (double dx = -1.5; dx <= 1.5; dx += 0.05) top = std::max(top, p.zAtX(x + dx));
  return top;
}

}  // namespace

TEST(LivePalate, TracingSensorPressedOnThePalateGivesItsContour) {
  SimOptions o;
  o.kind = SweepKind::PalateTrace;
  SessionSimulator sim(mngu0Layout(), o);
  const PalateShape& palate = sim.vocalTract().palate();
  const PalateRange r = rangeOf(palate);
  LivePalateEstimator est;
  const int trace = sim.traceChannel();
  for (int i = 0; i < 200 * 12; ++i) {  // two back-and-forth strokes
    const SimSample& s = sim.next();
    est.add(s.T_autokal_head.inverse() * s.poses[trace].pos_mm);
  }
  const LivePalateSnapshot snap = est.snapshot();
  ASSERT_GT(snap.points_mm.size(), 30u);
  EXPECT_EQ(snap.samples, 200 * 12);
  EXPECT_EQ(snap.segment_starts.size(), 1u);
  EXPECT_GT(snap.coverage, 0.95);
  EXPECT_NEAR(snap.x_min_mm, r.x_lo, 1.0);
  EXPECT_NEAR(snap.x_max_mm, r.x_hi, 1.0);
  double worst_above = -1e9, worst_below = 0;
  for (const Eigen::Vector3d& p : snap.points_mm) {
    const double e = p.z() - palate.zAtX(p.x());
    EXPECT_LE(p.z(), palateCapAt(palate, p.x()) + 1e-9) << p.x();
    worst_above = std::max(worst_above, e);
    worst_below = std::min(worst_below, e);
  }
  std::printf("trace: %zu points, error above %.3f, below %.3f mm\n", snap.points_mm.size(), worst_above, worst_below);
  // The envelope bins hold points of the palate itself (contact losses only lower a bin, and
  // each bin is visited many times); the smoothing's bias is |z''| sigma^2 / 2 < 0.12 mm
  // (|z''| < 0.11 /mm for this palate, sigma 1.5 mm), so 0.25 mm either way is twice that.
  EXPECT_LT(worst_above, 0.25);
  EXPECT_GT(worst_below, -0.25);
}

TEST(LivePalate, SpeechSessionEnvelopeStaysBelowThePalateAndReachesItWhereTheTongueTouches) {
  // The simulator's speech never brings the tongue coils within 5 mm of its palate (it has no
  // contact). Model a speaker whose tongue sits kLift higher: a lifted coil that would be above
  // the palate is held on it (contact), as the real palate stops the tongue.
  constexpr double kLift = 10.0;
  SimOptions o;
  o.seed = 3;
  SessionSimulator sim(mngu0Layout(), o);
  const PalateShape& palate = sim.vocalTract().palate();
  const PalateRange r = rangeOf(palate);
  LivePalateEstimator est;
  std::vector<int> contacts(200, 0);  // per 1 mm bin of x - r.x_lo
  int clamped = 0;
  for (int i = 0; i < 200 * 60; ++i) {
    Eigen::Matrix3Xd c = tongueCoilsHead(sim, sim.next());
    for (Eigen::Index k = 0; k < c.cols(); ++k) {
      c(2, k) += kLift;
      if (c(0, k) < r.x_lo || c(0, k) > r.x_hi) continue;
      const double top = palate.zAtX(c(0, k));
      if (c(2, k) >= top) {
        c(2, k) = top, ++clamped;
        ++contacts[static_cast<int>(c(0, k) - r.x_lo)];
      }
    }
    est.add(c);
  }
  const LivePalateSnapshot snap = est.snapshot();
  EXPECT_EQ(snap.samples + snap.rejected, 3 * 200 * 60);
  EXPECT_GT(clamped, 500);
  ASSERT_GT(snap.points_mm.size(), 20u);
  int touched = 0;
  double worst_above = -1e9, worst_touch = 0;
  for (const Eigen::Vector3d& p : snap.points_mm) {
    if (p.x() < r.x_lo || p.x() > r.x_hi) continue;
    const double e = p.z() - palate.zAtX(p.x());
    EXPECT_LE(p.z(), palateCapAt(palate, p.x()) + 1e-9) << p.x();
    worst_above = std::max(worst_above, e);
    // Contact in every bin within 2 sigma (3 mm): the envelope there is the palate itself (the
    // Gaussian weight beyond is < 2 %), and the smoothing's bias is |z''| sigma^2 / 2 < 0.12 mm
    // for this palate (|z''| < 0.11 /mm).
    const int b = static_cast<int>(p.x() - r.x_lo);
    bool all = b >= 3 && b + 3 < 200;
    for (int k = b - 3; all && k <= b + 3; ++k) all = contacts[k] > 0;
    if (all) {
      ++touched;
      worst_touch = std::max(worst_touch, std::abs(e));
    }
  }
  std::printf("speech (lift %.0f mm): %d clamped, %zu points, %d touched, coverage %.2f, worst above %.3f, worst at contact %.3f mm\n",
              kLift, clamped, snap.points_mm.size(), touched, snap.coverage, worst_above, worst_touch);
  EXPECT_GE(touched, 3);
  EXPECT_LT(worst_touch, 0.25);
}

TEST(LivePalate, IncrementalAndRejectsWhatIsNotMidsagittal) {
  LivePalateOptions o;
  o.smooth_mm = 0.0;
  LivePalateEstimator est(o);
  EXPECT_EQ(est.snapshot().points_mm.size(), 0u);
  const std::uint64_t v0 = est.version();
  est.add(Eigen::Vector3d(-20.2, 0.5, 3.0));
  est.add(Eigen::Vector3d(-20.7, -0.5, 4.0));   // same bin, higher: replaces
  est.add(Eigen::Vector3d(-20.5, 0.0, 2.0));    // lower: ignored
  est.add(Eigen::Vector3d(-30.5, 9.0, 9.0));    // off the midline
  est.add(Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  est.add(Eigen::Vector3d(-500.0, 0.0, 0.0));   // outside the range
  EXPECT_NE(est.version(), v0);
  EXPECT_DOUBLE_EQ(est.rawTopAt(-20.1), 4.0);
  EXPECT_TRUE(std::isnan(est.rawTopAt(-30.5)));
  const std::uint64_t v1 = est.version();
  est.add(Eigen::Vector3d(-20.5, 0.0, 1.0));
  EXPECT_EQ(est.version(), v1);  // nothing rose
  est.add(Eigen::Vector3d(-40.5, 0.0, 1.0));
  const LivePalateSnapshot s = est.snapshot();
  EXPECT_EQ(s.samples, 5);
  EXPECT_EQ(s.rejected, 3);
  ASSERT_EQ(s.points_mm.size(), 2u);
  EXPECT_EQ(s.segment_starts, (std::vector<int>{0, 1}));  // 20 mm gap > max_gap_mm
  EXPECT_DOUBLE_EQ(s.points_mm[0].x(), -20.7);
  EXPECT_DOUBLE_EQ(s.points_mm[0].z(), 4.0);
  EXPECT_NEAR(s.coverage, 2.0 / 21.0, 1e-12);
  est.reset();
  EXPECT_EQ(est.snapshot().points_mm.size(), 0u);
  LivePalateOptions bad;
  bad.bin_mm = 0;
  EXPECT_THROW(LivePalateEstimator{bad}, std::invalid_argument);
}
