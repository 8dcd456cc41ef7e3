// The session simulator: determinism, amplitudes = model(truth) without noise, noise statistics,
// rigid head motion shared by the reference coils, speech-like movement.
#include "server/core/sim/session_simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "server/core/model/orientation.hpp"
#include "server/core/sim/prng.hpp"

namespace emalive::core {
namespace {

SimOptions options(std::uint64_t seed, double noise) {
  SimOptions o;
  o.seed = seed;
  o.noise_digits = noise;
  return o;
}

TEST(Prng, GivesTheSameSequenceForASeedAndDifferentOnesForOthers) {
  Prng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.nextU64();
    EXPECT_EQ(x, b.nextU64());
    EXPECT_NE(x, c.nextU64());
  }
}

TEST(Prng, ReproducesKnownXoshiroOutputForSeedZero) {
  // splitmix64 from state 0 gives the first seeding word 0xE220A8397B1DCDAF (the reference
  // implementation's published value), so the generator is the standard one, not a lookalike.
  std::uint64_t s = 0;
  EXPECT_EQ(splitmix64(s), 0xE220A8397B1DCDAFull);
}

TEST(Prng, NormalDeviatesHaveUnitVarianceAndZeroMean) {
  Prng r(7);
  const int n = 200000;
  double sum = 0, sq = 0, q4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x, sq += x * x, q4 += x * x * x * x;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(q4 / n, 3.0, 0.05);  // Gaussian kurtosis, not merely unit variance
}

TEST(SessionSimulator, IsDeterministicForASeed) {
  SessionSimulator a(mngu0Layout(), options(5, 1.0)), b(mngu0Layout(), options(5, 1.0)),
      c(mngu0Layout(), options(6, 1.0));
  bool differs = false;
  for (int i = 0; i < 600; ++i) {
    const SimSample& sa = a.next();
    const SimSample& sb = b.next();
    const SimSample& sc = c.next();
    ASSERT_EQ(sa.amp, sb.amp) << "sample " << i;
    for (int ch = 0; ch < 12; ++ch) ASSERT_EQ(sa.poses[ch].pos_mm, sb.poses[ch].pos_mm);
    if (sa.poses[0].pos_mm != sc.poses[0].pos_mm) differs = true;
  }
  EXPECT_TRUE(differs) << "another seed must give another session";
}

TEST(SessionSimulator, NoiseLevelDoesNotChangeTheMotion) {
  SessionSimulator a(mngu0Layout(), options(9, 0.0)), b(mngu0Layout(), options(9, 5.0));
  for (int i = 0; i < 300; ++i) {
    const SimSample& sa = a.next();
    const SimSample& sb = b.next();
    for (int ch = 0; ch < 12; ++ch) ASSERT_EQ(sa.poses[ch].pos_mm, sb.poses[ch].pos_mm);
  }
}

TEST(SessionSimulator, NoiseFreeAmplitudesEqualTheModelOfTheTruth) {
  SessionSimulator sim(mngu0Layout(), options(3, 0.0));
  const Ag500Model model;
  for (int i = 0; i < 400; ++i) {
    const SimSample& s = sim.next();
    EXPECT_DOUBLE_EQ(s.t_s, i / 200.0);
    for (int ch = 0; ch < 12; ++ch) {
      EXPECT_NEAR(s.poses[ch].axis.norm(), 1.0, 1e-12);
      const Vec6 a = model.amplitudes(s.poses[ch].pos_mm, s.poses[ch].axis);
      for (int t = 0; t < 6; ++t) ASSERT_EQ(s.amp[6 * ch + t], a[t]) << "sample " << i << " ch " << ch;
    }
  }
}

TEST(SessionSimulator, NoiseHasTheRequestedStandardDeviationInDigits) {
  for (double digits : {1.0, 3.0}) {
    SessionSimulator sim(mngu0Layout(), options(11, digits));
    const Ag500Model model;
    double sum = 0, sq = 0;
    long n = 0;
    for (int i = 0; i < 4000; ++i) {
      const SimSample& s = sim.next();
      for (int ch = 0; ch < 12; ++ch) {
        const Vec6 a = model.amplitudes(s.poses[ch].pos_mm, s.poses[ch].axis);
        for (int t = 0; t < 6; ++t) {
          const double e = (s.amp[6 * ch + t] - a[t]) * 2500.0;
          sum += e, sq += e * e, ++n;
        }
      }
    }
    const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4.0 * digits / std::sqrt(double(n)));
    EXPECT_NEAR(sd, digits, 4.0 * digits * std::sqrt(0.5 / n)) << "requested " << digits;
  }
}

TEST(SessionSimulator, ReferenceCoilsMoveRigidlyWithTheTrueHeadPose) {
  SimOptions o = options(4, 0.0);
  SessionSimulator sim(mngu0Layout(), o);
  const SensorLayout layout = mngu0Layout();
  const Eigen::Isometry3d rest_inv = sim.restHeadPose().inverse();
  double max_shift = 0, max_angle = 0;
  for (int i = 0; i < 200 * 60; ++i) {
    const SimSample& s = sim.next();
    const Eigen::Isometry3d head_inv = s.T_autokal_head.inverse();
    for (int ch : layout.referenceChannels()) {
      // In the true head frame each reference coil sits still at its rest pose.
      const Eigen::Vector3d rest_h = rest_inv * layout.channels[ch].rest_pos_mm;
      ASSERT_LT((head_inv * s.poses[ch].pos_mm - rest_h).norm(), 1e-9);
      max_shift = std::max(max_shift, (s.poses[ch].pos_mm - layout.channels[ch].rest_pos_mm).norm());
    }
    const Eigen::AngleAxisd aa((rest_inv * s.T_autokal_head).linear());
    max_angle = std::max(max_angle, std::abs(aa.angle()) * 180 / M_PI);
  }
  // "A slow head drift of a few mm and a few degrees".
  EXPECT_GT(max_shift, 1.0);
  EXPECT_LT(max_shift, 15.0);
  EXPECT_GT(max_angle, 0.5);
  EXPECT_LT(max_angle, 8.0);
}

TEST(SessionSimulator, StartsAtTheRestPose) {
  SessionSimulator sim(mngu0Layout(), options(4, 0.0));
  const SimSample& s = sim.next();
  EXPECT_TRUE(s.T_autokal_head.isApprox(sim.restHeadPose(), 1e-12));
}

TEST(SessionSimulator, TongueAndJawMoveAtSyllableRate) {
  SessionSimulator sim(mngu0Layout(), options(8, 0.0));
  const SensorLayout layout = mngu0Layout();
  const int jaw = layout.findRole(SensorRole::Jaw), tip = layout.findRole(SensorRole::TongueTip);
  const int n = 200 * 30;
  std::vector<double> jz(n), tz(n);
  double tip_pitch_min = 90, tip_pitch_max = -90;
  for (int i = 0; i < n; ++i) {
    const SimSample& s = sim.next();
    const Eigen::Isometry3d inv = s.T_autokal_head.inverse();
    jz[i] = (inv * s.poses[jaw].pos_mm).z();
    tz[i] = (inv * s.poses[tip].pos_mm).z();
    const double th = anglesFromAxis_deg(inv.linear() * s.poses[tip].axis).theta_deg;
    tip_pitch_min = std::min(tip_pitch_min, th), tip_pitch_max = std::max(tip_pitch_max, th);
  }
  // Count jaw opening cycles: crossings of the mean going down.
  double mean = 0;
  for (double v : jz) mean += v / n;
  int cycles = 0;
  for (int i = 1; i < n; ++i) cycles += (jz[i - 1] >= mean && jz[i] < mean);
  EXPECT_GE(cycles / 30.0, 2.5);
  EXPECT_LE(cycles / 30.0, 8.0);
  const auto [jmin, jmax] = std::minmax_element(jz.begin(), jz.end());
  EXPECT_GT(*jmax - *jmin, 5.0);   // jaw opening of several mm
  EXPECT_LT(*jmax - *jmin, 25.0);
  // Tongue rides on the jaw: the tip's height correlates with the jaw's.
  double sj = 0, st = 0, sjj = 0, stt = 0, sjt = 0;
  for (int i = 0; i < n; ++i) sj += jz[i], st += tz[i], sjj += jz[i] * jz[i], stt += tz[i] * tz[i], sjt += jz[i] * tz[i];
  const double r = (sjt - sj * st / n) / std::sqrt((sjj - sj * sj / n) * (stt - st * st / n));
  EXPECT_GT(r, 0.3);
  EXPECT_GT(tip_pitch_max - tip_pitch_min, 10.0);  // tongue coils change orientation
}

TEST(SessionSimulator, KeepsEverySensorWithinTheMeasurementVolume) {
  SessionSimulator sim(mngu0Layout(), options(2, 0.0));
  for (int i = 0; i < 200 * 20; ++i) {
    const SimSample& s = sim.next();
    for (const auto& p : s.poses) ASSERT_LT(p.pos_mm.norm(), 130.0);
  }
}

TEST(SessionSimulator, UnusedChannelsStayFixedInTheAutokalFrame) {
  SessionSimulator sim(mngu0Layout(), options(2, 0.0));
  const SensorLayout layout = mngu0Layout();
  for (int i = 0; i < 2000; ++i) {
    const SimSample& s = sim.next();
    for (int c = 0; c < 12; ++c) {
      if (layout.channels[c].role == SensorRole::Unused) {
        ASSERT_EQ(s.poses[c].pos_mm, layout.channels[c].rest_pos_mm);
      }
    }
  }
}

TEST(SessionSimulator, RejectsALayoutWithoutReferenceCoils) {
  SensorLayout l = mngu0Layout();
  for (auto& c : l.channels)
    if (isReferenceRole(c.role)) c.role = SensorRole::Other;
  EXPECT_THROW(SessionSimulator(l, SimOptions{}), std::invalid_argument);
}

TEST(AmplitudeSynth, MissingPosesGiveNaNAndNoiseFreeEqualsModel) {
  AmplitudeSynth synth(0.0, 1);
  std::vector<CoilPose> poses = {{Vec3(10, -20, 30), axisFromAngles_deg(30, 40)}, CoilPose::missing()};
  std::vector<float> out(12);
  synth.amplitudesForPoses(poses, out.data());
  const Vec6 a = Ag500Model().amplitudes(poses[0].pos_mm, poses[0].axis);
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(out[t], static_cast<float>(a[t]));
    EXPECT_TRUE(std::isnan(out[6 + t]));
  }
}

}  // namespace
}  // namespace emalive::core
