// The solver on simulated data: exact recovery without noise, efficiency against the
// Cramer-Rao bound with one digit of noise, a 60 s twelve-sensor session, cold starts anywhere in
// the measurement volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "server/core/model/orientation.hpp"
#include "server/core/solve/cramer_rao.hpp"
#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "tests/core/solver_test_support.hpp"

namespace emalive::core {
namespace {

using test::kDigit;

// Twelve speech-like sensors spread over the region a head occupies in the cube.
Vec3 sensorCentre(int c) {
  const double x = -40 + 16 * (c % 6), y = (c / 6 == 0 ? -25 : 30), z = -30 + 10 * (c % 4);
  return Vec3(x, y, z);
}

TEST(SolverSim, NoiseFreeSessionRecoversEverySensorExactly) {
  const SolverOptions options;
  FrameSolver solver(options, T6Polarity::New, kAg500Channels);
  double worst_mm = 0, worst_deg = 0;
  int solved = 0, uncertain = 0;
  for (int c = 0; c < kAg500Channels; ++c) {
    const auto track = test::simulateTrack(solver.model(), 100 + c, 2000, 200, sensorCentre(c), 20, 0);
    for (std::size_t i = 0; i < track.size(); ++i) {
      const SolveSummary r = solver.solveChannel(c, track[i].amplitudes);
      // Poorly conditioned poses may be reported Uncertain (position_sigma_mm), but all carry a pose.
      ASSERT_TRUE(hasPose(r.status)) << "channel " << c << " sample " << i << " " << statusName(r.status);
      uncertain += r.status == SolveStatus::Uncertain;
      const double e_mm = (r.pose.p_mm - track[i].truth.p_mm).norm();
      const double e_deg = angleBetween_deg(r.pose.axis, track[i].truth.axis);
      worst_mm = std::max(worst_mm, e_mm);
      worst_deg = std::max(worst_deg, e_deg);
      ++solved;
    }
  }
  std::printf("noise-free: %d samples (%d uncertain), worst position error %.2e mm, worst axis error %.2e deg\n",
              solved, uncertain, worst_mm, worst_deg);
  EXPECT_LT(worst_mm, 0.001);
  EXPECT_LT(worst_deg, 0.01);
}

TEST(SolverSim, PositionErrorWithOneDigitNoiseIsWithinTwentyPercentOfCramerRao) {
  const SolverOptions options;
  const Ag500Model model;
  GlobalSearch search(model, options);
  const Vec3 positions[] = {Vec3(0, 0, 0), Vec3(0, 60, -40), Vec3(40, -30, 20), Vec3(-50, 20, 30), Vec3(20, 40, -60)};
  const Vec3 axes[] = {Vec3(1, 0, 0), axisFromAngles_deg(120, -60), axisFromAngles_deg(45, 30),
                       axisFromAngles_deg(-100, 80), axisFromAngles_deg(10, -20)};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0, 1);
  const int draws = 4000;
  std::printf("pose                    CRB_mm   RMS_mm   ratio\n");
  for (int k = 0; k < 5; ++k) {
    SensorPose truth;
    truth.p_mm = positions[k];
    truth.axis = axes[k].normalized();
    const double crb = positionCramerRaoBound_mm(model, truth, kDigit);
    const Vec6 clean = model.amplitudes(truth.p_mm, truth.axis);
    // A static sensor tracked over noisy samples: every sample is an independent estimate.
    ChannelTracker tracker(search, model, options);
    double sum2 = 0;
    int n = 0;
    for (int i = 0; i < draws; ++i) {
      Vec6 a = clean;
      for (int t = 0; t < 6; ++t) a[t] += kDigit * gauss(rng);
      const SolveSummary r = tracker.solve(a);
      ASSERT_TRUE(hasPose(r.status)) << "draw " << i;
      sum2 += (r.pose.p_mm - truth.p_mm).squaredNorm();
      ++n;
    }
    const double rms = std::sqrt(sum2 / n);
    std::printf("(%5.0f %5.0f %5.0f)      %7.4f  %7.4f  %5.3f\n", truth.p_mm.x(), truth.p_mm.y(), truth.p_mm.z(), crb,
                rms, rms / crb);
    EXPECT_NEAR(rms / crb, 1.0, 0.2) << "pose " << k;
  }
}

// A realistic 60 s session (the project's simulator, mngu0 layout: tongue, lips, jaw, four
// reference coils, two unused, slow head drift) with one digit of noise.
TEST(SolverSim, SixtySecondNoisySessionHasNoFlipsAndFlagsLargeErrors) {
  SolverOptions options;
  FrameSolver solver(options, T6Polarity::New, kAg500Channels);
  SimOptions sim_options;
  sim_options.seed = 3;
  sim_options.noise_digits = 1;
  SessionSimulator sim(mngu0Layout(), sim_options);
  const int samples = 60 * 200;
  long total = 0, not_converged = 0, flips = 0;
  long large[kAg500Channels] = {}, large_converged[kAg500Channels] = {}, unexplained_converged = 0;
  double worst_crb[kAg500Channels] = {};
  std::vector<double> errors;
  int status_count[5] = {};
  std::vector<SolveSummary> out(kAg500Channels);
  std::vector<float> amp(6 * kAg500Channels);
  for (int i = 0; i < samples; ++i) {
    const SimSample& s = sim.next();
    for (int k = 0; k < 6 * kAg500Channels; ++k) amp[k] = static_cast<float>(s.amp[k]);
    solver.solveFrame(amp.data(), out.data());
    for (int c = 0; c < kAg500Channels; ++c) {
      const SolveSummary& r = out[c];
      SensorPose truth;
      truth.p_mm = s.poses[c].pos_mm;
      truth.axis = s.poses[c].axis;
      worst_crb[c] = std::max(worst_crb[c], positionCramerRaoBound_mm(solver.model(), truth, kDigit));
      ++total;
      ++status_count[static_cast<int>(r.status)];
      if (r.status != SolveStatus::Converged) ++not_converged;
      if (!hasPose(r.status)) continue;
      if (r.pose.axis.dot(truth.axis) < 0) ++flips;  // a 180-degree flip
      const double e = (r.pose.p_mm - truth.p_mm).norm();
      errors.push_back(e);
      if (e > 1) {
        ++large[c];
        if (r.status == SolveStatus::Converged) {
          ++large_converged[c];
          // Beyond what the noise explains at this pose: a wrong branch passed on as good.
          if (e > 5 * r.position_sigma_mm) ++unexplained_converged;
        }
      }
    }
  }
  std::sort(errors.begin(), errors.end());
  std::printf("60 s mngu0 session, 1 digit noise: %ld samples; converged %d recovered %d uncertain %d failed %d "
              "missing %d; errors median %.3f p95 %.3f p99.9 %.3f max %.3f mm; %ld flips\n",
              total, status_count[0], status_count[1], status_count[2], status_count[3], status_count[4],
              errors[errors.size() / 2], errors[errors.size() * 95 / 100], errors[errors.size() * 999 / 1000],
              errors.back(), flips);
  std::printf("channel  worst_CRB_mm  samples>1mm  of_them_converged\n");
  for (int c = 0; c < kAg500Channels; ++c) {
    std::printf("%7d  %12.3f  %11ld  %17ld\n", c + 1, worst_crb[c], large[c], large_converged[c]);
    // Where the Cramer-Rao bound stays well below 1 mm, noise cannot explain a 1 mm error: every
    // such sample must be flagged.
    if (worst_crb[c] < 0.25) {
      EXPECT_EQ(large_converged[c], 0) << "channel " << c + 1;
    }
  }
  EXPECT_EQ(flips, 0);
  EXPECT_EQ(unexplained_converged, 0);
  EXPECT_LE(not_converged, total / 1000);
}

// rms_start is set for simulated data (rms ~0.4 at one digit of noise): the default (30) suits
// real AG500 data, whose model error gives rms ~5.
TEST(SolverSim, ColdStartFindsTheTruePoseAnywhereInTheVolume) {
  SolverOptions options;
  options.rms_start = 3;
  const Ag500Model model;
  GlobalSearch search(model, options);
  ChannelTracker tracker(search, model, options);
  std::mt19937_64 rng(11);
  const int n = 10000;
  int found = 0, wrong_but_good = 0;
  for (int i = 0; i < n; ++i) {
    const SensorPose truth = test::randomPose(rng, 150);
    tracker.reset();
    const SolveSummary r = tracker.solve(model.amplitudes(truth.p_mm, truth.axis));
    const bool ok = hasPose(r.status) && (r.pose.p_mm - truth.p_mm).norm() < 0.001 &&
                    angleBetween_deg(r.pose.axis, truth.axis) < 0.01;
    found += ok;
    // A miss must never be passed on as a good pose.
    if (!ok && r.status == SolveStatus::Converged) {
      ++wrong_but_good;
      std::printf("  converged miss: truth (%.2f %.2f %.2f) error %.4g mm, %.4g deg, rms %.3f\n", truth.p_mm.x(),
                  truth.p_mm.y(), truth.p_mm.z(), (r.pose.p_mm - truth.p_mm).norm(),
                  angleBetween_deg(r.pose.axis, truth.axis), r.rms);
    }
  }
  std::printf("cold start, noise-free, ball of 150 mm: %d / %d found (%.3f %%), %d wrong poses marked converged\n",
              found, n, 100.0 * found / n, wrong_but_good);
  EXPECT_GE(found, n * 999 / 1000);
  EXPECT_EQ(wrong_but_good, 0);
}

TEST(SolverSim, ColdStartWithNoiseMarksAmbiguousSolutions) {
  SolverOptions options;
  options.rms_start = 3;
  const Ag500Model model;
  GlobalSearch search(model, options);
  ChannelTracker tracker(search, model, options);
  std::mt19937_64 rng(12);
  std::normal_distribution<double> gauss(0, 1);
  const int n = 5000;
  int within = 0, far_converged = 0, unexplained = 0, status_count[5] = {};
  for (int i = 0; i < n; ++i) {
    const SensorPose truth = test::randomPose(rng, 150);
    Vec6 a = model.amplitudes(truth.p_mm, truth.axis);
    for (int t = 0; t < 6; ++t) a[t] += kDigit * gauss(rng);
    tracker.reset();
    const SolveSummary r = tracker.solve(a);
    ++status_count[static_cast<int>(r.status)];
    const bool near = hasPose(r.status) && (r.pose.p_mm - truth.p_mm).norm() < 1;
    within += near;
    if (!near && r.status == SolveStatus::Converged) {
      ++far_converged;
      // Noise alone moves poorly conditioned poses by a few sigma; more is a wrong minimum.
      if ((r.pose.p_mm - truth.p_mm).norm() > 5 * r.position_sigma_mm) ++unexplained;
    }
  }
  std::printf("cold start, 1 digit noise: %d / %d within 1 mm; converged %d recovered %d uncertain %d failed %d; "
              "%d farther than 1 mm marked converged, %d of them beyond 5 sigma\n",
              within, n, status_count[0], status_count[1], status_count[2], status_count[3], far_converged, unexplained);
  EXPECT_GE(within, n * 98 / 100);
  // Open point (see docs/solver.md): a few noisy cold starts land on a near-exact false branch
  // the search cannot tell from the truth; the bound is the 0.1 % the issue allows for flags.
  EXPECT_LE(unexplained, n / 1000);
}

}  // namespace
}  // namespace emalive::core
