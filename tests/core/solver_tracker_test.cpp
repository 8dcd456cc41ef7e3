// The per-channel tracker and the local solver on hand-made cases: input checks, failed samples
// carry no pose, the poles, calibration, options validation, track loss and restart.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "server/core/model/orientation.hpp"
#include "server/core/solve/cramer_rao.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "tests/core/solver_test_support.hpp"

namespace emalive::core {
namespace {

class SolverTracker : public ::testing::Test {
 protected:
  SolverOptions options_;
  Ag500Model model_;
  GlobalSearch search_{model_, options_};
};

TEST_F(SolverTracker, DefaultOptionsAreValidAndBadFieldsAreNamed) {
  EXPECT_EQ(SolverOptions().validate(), "");
  SolverOptions o;
  o.rms_fail = -1;
  EXPECT_NE(o.validate().find("rms_fail"), std::string::npos);
  o = SolverOptions();
  o.global_candidates = kMaxGlobalCandidates + 1;
  EXPECT_NE(o.validate().find("global_candidates"), std::string::npos);
  o = SolverOptions();
  o.sample_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.validate().find("sample_rate_hz"), std::string::npos);
  o = SolverOptions();
  o.rms_start = o.rms_fail + 1;
  EXPECT_NE(o.validate().find("rms_start"), std::string::npos);
}

TEST_F(SolverTracker, NonFiniteDeadAndSaturatedInputsAreMissingWithoutPose) {
  ChannelTracker tracker(search_, model_, options_);
  Vec6 a = model_.amplitudes(Vec3(10, 20, -30), axisFromAngles_deg(30, 10));
  ASSERT_EQ(tracker.solve(a).status, SolveStatus::Converged);
  struct Case {
    Vec6 amp;
    InputIssue issue;
  } cases[] = {
      {a, InputIssue::NonFinite}, {a, InputIssue::NonFinite}, {Vec6::Zero(), InputIssue::Dead}, {a, InputIssue::Saturated}};
  cases[0].amp[2] = std::numeric_limits<double>::quiet_NaN();
  cases[1].amp[5] = std::numeric_limits<double>::infinity();
  cases[3].amp[1] = 20;
  for (const Case& c : cases) {
    const SolveSummary r = tracker.solve(c.amp);
    EXPECT_EQ(r.status, SolveStatus::MissingInput);
    EXPECT_EQ(r.input_issue, c.issue) << inputIssueName(r.input_issue);
    EXPECT_FALSE(r.pose.p_mm.allFinite());
    EXPECT_FALSE(hasPose(r.status));
  }
  // The track survives a short gap.
  const SolveSummary r = tracker.solve(a);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_FALSE(r.global_search);
  EXPECT_LT((r.pose.p_mm - Vec3(10, 20, -30)).norm(), 1e-6);
}

TEST_F(SolverTracker, AmplitudesThatFitNothingAreFailedWithoutPose) {
  ChannelTracker tracker(search_, model_, options_);
  Vec6 garbage;
  garbage << 2.0, 2.0, 2.0, 2.0, 2.0, 2.0;  // all equal: no dipole pose gives this
  for (int i = 0; i < 3; ++i) {
    const SolveSummary r = tracker.solve(garbage);
    EXPECT_EQ(r.status, SolveStatus::Failed) << "rms " << r.rms;
    EXPECT_GT(r.rms, options_.rms_start);
    EXPECT_FALSE(r.pose.p_mm.allFinite());
  }
  // A good sample afterwards starts a track (cold start).
  const Vec3 p(-20, 5, 15);
  const SolveSummary r = tracker.solve(model_.amplitudes(p, Vec3(0, 0, 1)));
  EXPECT_TRUE(hasPose(r.status));
  EXPECT_TRUE(r.global_search);
  EXPECT_LT((r.pose.p_mm - p).norm(), 1e-6);
}

// Issue 14: garbage amplitudes ran the global search on every sample of every channel. A channel
// that keeps failing backs off (every 2nd, 4th, ... up to every 64th sample) and still finds a
// returning coil within search_backoff_max_interval samples.
TEST_F(SolverTracker, AChannelThatKeepsFailingBacksOffItsSearchesAndFindsAReturningCoilInBoundedTime) {
  ChannelTracker tracker(search_, model_, options_);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const int n = 4000;  // 20 s at 200 Hz
  int searches = 0, failed = 0;
  for (int i = 0; i < n; ++i) {
    Vec6 a;
    for (int k = 0; k < 6; ++k) a[k] = u(rng);
    const SolveSummary r = tracker.solve(a);
    searches += r.global_search ? 1 : 0;
    failed += r.status == SolveStatus::Failed ? 1 : 0;
    EXPECT_FALSE(hasPose(r.status)) << "sample " << i << " rms " << r.rms;
  }
  EXPECT_EQ(failed, n) << "every garbage sample is failed, searched or not";
  // search_backoff_after searches, then intervals 2, 4, ..., 64 (6 of them, 126 samples), then
  // one per 64 samples.
  const int expected = options_.search_backoff_after + 6 + (n - options_.search_backoff_after - 126) / 64;
  EXPECT_NEAR(searches, expected, 2) << "global searches in " << n << " samples of garbage";
  // The coil comes back: at most search_backoff_max_interval samples until it has a pose.
  const Vec3 p(10, -25, 20);
  int found_after = -1;
  for (int i = 0; i < 2 * options_.search_backoff_max_interval && found_after < 0; ++i) {
    const SolveSummary r = tracker.solve(model_.amplitudes(p, Vec3(0, 0.6, 0.8)));
    if (hasPose(r.status)) {
      found_after = i + 1;
      EXPECT_LT((r.pose.p_mm - p).norm(), 1e-6);
    }
  }
  EXPECT_GE(found_after, 1);
  EXPECT_LE(found_after, options_.search_backoff_max_interval);
  RecordProperty("samples_to_recover", found_after);
  // A track found resets the backoff: the next loss searches at once.
  Vec6 zero_fit;
  zero_fit << 2.0, 2.0, 2.0, 2.0, 2.0, 2.0;
  tracker.reset();
  EXPECT_TRUE(tracker.solve(zero_fit).global_search);
}

TEST_F(SolverTracker, BackoffCanBeTurnedOff) {
  SolverOptions o = options_;
  o.search_backoff_after = 0;
  ChannelTracker tracker(search_, model_, o);
  Vec6 garbage;
  garbage << 2.0, 2.0, 2.0, 2.0, 2.0, 2.0;
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(tracker.solve(garbage).global_search) << i;
  o.search_backoff_max_interval = 0;
  EXPECT_NE(o.validate().find("search_backoff_max_interval"), std::string::npos);
}

TEST_F(SolverTracker, TracksThroughThePolesWithoutSticking) {
  ChannelTracker tracker(search_, model_, options_);
  // The axis sweeps over the north pole (theta = 90) and back, 0.5 degree per sample.
  const Vec3 p(15, -10, 5);
  double worst = 0;
  for (int i = 0; i <= 360; ++i) {
    const double theta = 60 + 0.5 * i;  // past 90 the axis comes down the other side
    const Vec3 axis = axisFromAngles_deg(0, theta);
    const SolveSummary r = tracker.solve(model_.amplitudes(p, axis));
    ASSERT_TRUE(hasPose(r.status)) << "theta " << theta;
    worst = std::max(worst, angleBetween_deg(r.pose.axis, axis));
    EXPECT_LT((r.pose.p_mm - p).norm(), 1e-5) << "theta " << theta;
  }
  EXPECT_LT(worst, 1e-4);
}

TEST_F(SolverTracker, UsesTheChannelCalibrationAndPolarity) {
  Vec6 cf;
  cf << 0.93, 1.07, 1.01, 0.96, -1.04, 0.99;  // transmitter 5 reversed
  const Ag500Model old_model(T6Polarity::Old);
  GlobalSearch old_search(old_model, options_);
  ChannelTracker tracker(old_search, old_model, options_, cf);
  const Vec3 p(-30, 25, -10), axis = axisFromAngles_deg(-120, 40);
  const SolveSummary r = tracker.solve(old_model.amplitudes(p, axis, cf));
  ASSERT_TRUE(hasPose(r.status));
  EXPECT_LT((r.pose.p_mm - p).norm(), 1e-6);
  EXPECT_LT(angleBetween_deg(r.pose.axis, axis), 1e-5);
}

TEST_F(SolverTracker, AnImplausibleJumpIsCrossCheckedAndTheBetterPoseKept) {
  ChannelTracker tracker(search_, model_, options_);
  const Vec3 axis = axisFromAngles_deg(10, 20);
  ASSERT_TRUE(hasPose(tracker.solve(model_.amplitudes(Vec3(0, 0, 0), axis)).status));
  ASSERT_EQ(tracker.solve(model_.amplitudes(Vec3(0.1, 0, 0), axis)).status, SolveStatus::Converged);
  // 60 mm in 5 ms: the warm start cannot follow; the global search must find it.
  const SolveSummary r = tracker.solve(model_.amplitudes(Vec3(60, 0, 0), axis));
  EXPECT_TRUE(r.global_search);
  EXPECT_EQ(r.status, SolveStatus::Recovered);
  EXPECT_LT((r.pose.p_mm - Vec3(60, 0, 0)).norm(), 1e-6);
}

TEST_F(SolverTracker, ALongGapDropsTheTrackAndTheNextSampleIsAColdStart) {
  ChannelTracker tracker(search_, model_, options_);
  const Vec6 a = model_.amplitudes(Vec3(5, 5, 5), Vec3(0, 1, 0));
  ASSERT_TRUE(hasPose(tracker.solve(a).status));
  Vec6 nan = a;
  nan[0] = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= options_.max_gap_samples; ++i) tracker.solve(nan);
  const SolveSummary r = tracker.solve(model_.amplitudes(Vec3(-50, 40, 10), Vec3(0, 1, 0)));
  EXPECT_TRUE(r.global_search);
  EXPECT_EQ(r.status, SolveStatus::Converged);  // an unambiguous cold start, not a jump
}

TEST_F(SolverTracker, CramerRaoBoundGrowsOffCentre) {
  SensorPose centre, off;
  centre.axis = off.axis = Vec3(1, 0, 0);
  off.p_mm = Vec3(0, 60, -40);
  const double a = positionCramerRaoBound_mm(model_, centre, test::kDigit);
  const double b = positionCramerRaoBound_mm(model_, off, test::kDigit);
  EXPECT_GT(a, 0.01);
  EXPECT_GT(b, a);
  // Linear in sigma.
  EXPECT_NEAR(positionCramerRaoBound_mm(model_, off, 2 * test::kDigit), 2 * b, 1e-12);
}

}  // namespace
}  // namespace emalive::core
