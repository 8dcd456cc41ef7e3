// The solver on the real AG500 demo trial (spec ag500.md §4, §9): channel 1 against TAPADM's
// stored result, and all 12 channels' rms distribution and failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "server/core/model/orientation.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "tests/test_support.hpp"

namespace emalive::core {
namespace {

std::vector<float> readFloats(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

// The demo trial was decimated x8 to 25 Hz (spec §9).
SolverOptions demoOptions() {
  SolverOptions o;
  o.sample_rate_hz = 25;
  return o;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

class SolverTapadm : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto dir = test::sharedDataDir() / "ag500-tapadm-demo";
    if (test::sharedDataDir().empty() || !std::filesystem::exists(dir / "0001.pos")) return;
    amp_ = readFloats(dir / "0001.amp");
    pos_ = readFloats(dir / "0001.pos");
  }
  std::vector<float> amp_, pos_;
};

TEST_F(SolverTapadm, ChannelOneMatchesTapadmWhereBothAgreeAndIsBetterOrUncertainElsewhere) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.pos");
  const std::size_t samples = amp_.size() / 72;
  ASSERT_EQ(samples, 250u);
  ASSERT_EQ(pos_.size(), samples * 84);
  const SolverOptions options = demoOptions();
  ASSERT_EQ(options.validate(), "");
  FrameSolver solver(options, T6Polarity::New, 1);
  std::vector<double> distances;
  int compared = 0, same_branch = 0, worst_same_index = -1;
  double worst_same = 0;
  std::printf("channel 1 samples (1-based) differing from TAPADM by > 1 mm:\n");
  std::printf("  sample  dist_mm  our_rms  tapadm_rms  status\n");
  for (std::size_t s = 0; s < samples; ++s) {
    Vec6 a;
    for (int t = 0; t < 6; ++t) a[t] = amp_[72 * s + t];
    const SolveSummary r = solver.solveChannel(0, a);
    if (s < 7) {
      EXPECT_EQ(r.status, SolveStatus::Failed) << "sample " << s + 1 << " rms " << r.rms;
    }
    const float* q = &pos_[84 * s];
    if (q[6] != 1.0f || !(q[5] < 50)) continue;  // TAPADM converged with rms < 50
    ++compared;
    const Vec3 tp(q[0], q[1], q[2]);
    const double d = hasPose(r.status) ? (r.pose.p_mm - tp).norm() : std::numeric_limits<double>::infinity();
    distances.push_back(d);
    if (d <= 1) {
      ++same_branch;
      if (d > worst_same) {
        worst_same = d;
        worst_same_index = static_cast<int>(s + 1);
      }
      // TAPADM may store the antipodal axis: compare unsigned.
      EXPECT_LT(angleBetween_deg(r.pose.axis, axisFromAngles_deg(q[3], q[4]), true), 0.05) << "sample " << s + 1;
    } else {
      std::printf("  %6zu  %7.2f  %7.3f  %10.3f  %s\n", s + 1, d, r.rms, q[5], statusName(r.status));
      EXPECT_TRUE(r.rms < q[5] || r.status == SolveStatus::Uncertain || !hasPose(r.status))
          << "sample " << s + 1 << ": " << d << " mm from TAPADM with rms " << r.rms << " >= " << q[5];
    }
  }
  const double median = percentile(distances, 0.5);
  std::printf("compared %d samples (TAPADM converged, rms < 50): median distance %.5f mm; %d on the same "
              "branch (<= 1 mm), worst %.5f mm at sample %d\n",
              compared, median, same_branch, worst_same, worst_same_index);
  EXPECT_GT(compared, 150);
  EXPECT_LE(median, 0.05);
  EXPECT_LE(worst_same, 0.01);
}

TEST_F(SolverTapadm, AllTwelveChannelsFitWithLowRms) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  const std::size_t samples = amp_.size() / 72;
  FrameSolver solver(demoOptions(), T6Polarity::New, kAg500Channels);
  std::vector<SolveSummary> out(kAg500Channels);
  std::vector<std::vector<double>> rms(kAg500Channels);
  std::vector<int> failed(kAg500Channels), uncertain(kAg500Channels), recovered(kAg500Channels);
  for (std::size_t s = 0; s < samples; ++s) {
    solver.solveFrame(&amp_[72 * s], out.data());
    for (int c = 0; c < kAg500Channels; ++c) {
      if (hasPose(out[c].status)) rms[c].push_back(out[c].rms);
      failed[c] += !hasPose(out[c].status);
      uncertain[c] += out[c].status == SolveStatus::Uncertain;
      recovered[c] += out[c].status == SolveStatus::Recovered;
    }
  }
  std::printf("channel  solved  failed  uncertain  recovered  rms p5    p50     p95     max\n");
  int total_failed = 0;
  std::vector<double> all;
  for (int c = 0; c < kAg500Channels; ++c) {
    std::printf("%7d  %6zu  %6d  %9d  %9d  %6.2f  %6.2f  %6.2f  %6.2f\n", c + 1, rms[c].size(), failed[c],
                uncertain[c], recovered[c], percentile(rms[c], 0.05), percentile(rms[c], 0.5),
                percentile(rms[c], 0.95), percentile(rms[c], 1.0));
    total_failed += failed[c];
    all.insert(all.end(), rms[c].begin(), rms[c].end());
    // The start-up transient (samples 1-7) fits nothing on any channel.
    EXPECT_GE(failed[c], 7) << "channel " << c + 1;
  }
  std::printf("all channels: %zu solved, %d failed of %zu; rms p50 %.2f p95 %.2f\n", all.size(), total_failed,
              samples * kAg500Channels, percentile(all, 0.5), percentile(all, 0.95));
  EXPECT_LT(percentile(all, 0.5), 10.0);
  EXPECT_LT(total_failed, static_cast<int>(samples * kAg500Channels / 10));
}

}  // namespace
}  // namespace emalive::core
