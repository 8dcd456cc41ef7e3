// The AG500 forward model: spec test vectors, analytic Jacobians against finite differences, and
// the real TAPADM demo trial (model(TAPADM pose) = measured - TAPADM residual).
#include "server/core/model/ag500_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "server/core/model/orientation.hpp"
#include "tests/test_support.hpp"

namespace emalive::core {
namespace {

struct Vector {
  double x, y, z, phi, theta;
  double a[6];
};

// Spec ag500.md §3, CF = 1.
const Vector kVectors[] = {
    {0, 0, 0, 0, 0, {-0.57735, 1.224745, -0.57735, 1.224745, -0.57735, 1.224745}},
    {0, 0, 0, 45, 30, {-0.99069, 0.876826, -0.124665, 0.010801, 0.054695, 1.362372}},
    {40, -30, 20, 120, -60, {0.132784, -0.787866, 0.88375, -0.184962, -0.836396, -0.071456}},
};

TEST(Ag500Model, ReproducesSpecTestVectors) {
  const Ag500Model model;
  for (const auto& v : kVectors) {
    const Vec6 a = model.amplitudes(Vec3(v.x, v.y, v.z), axisFromAngles_deg(v.phi, v.theta));
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(a[i], v.a[i], 1e-6) << "transmitter " << i + 1;
  }
}

TEST(Ag500Model, OldT6PolarityChangesOnlyTransmitterSix) {
  const Ag500Model neu(T6Polarity::New), old(T6Polarity::Old);
  const Vec3 p(40, -30, 20);
  const Vec3 o = axisFromAngles_deg(120, -60);
  const Vec6 a = neu.amplitudes(p, o), b = old.amplitudes(p, o);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(a[i], b[i]);
  EXPECT_GT(std::abs(a[5] - b[5]), 1e-3);
}

TEST(Ag500Model, ReversedAxisNegatesAllAmplitudes) {
  const Ag500Model model;
  const Vec3 p(12, 34, -56);
  const Vec3 o = axisFromAngles_deg(-70, 20);
  const Vec6 a = model.amplitudes(p, o), b = model.amplitudes(p, -o);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(a[i], -b[i]);
}

TEST(Ag500Model, CalibrationFactorsScaleEachTransmitter) {
  const Ag500Model model;
  const Vec3 p(5, -8, 13), o = axisFromAngles_deg(10, 40);
  Vec6 cf;
  cf << 0.9, 1.1, 1.0, 0.95, 1.05, 1.2;
  const Vec6 a = model.amplitudes(p, o), b = model.amplitudes(p, o, cf);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(b[i], a[i] * cf[i], 1e-15);
}

TEST(Ag500Model, AnalyticJacobianMatchesCentralDifferences) {
  const Ag500Model model;
  Vec6 cf;
  cf << 0.97, 1.02, 1.0, 0.99, 1.03, 1.01;
  const Vec3 poses[] = {Vec3(0, 0, 0), Vec3(40, -30, 20), Vec3(0, 60, -40), Vec3(-70, 25, 80)};
  const Vec3 axes[] = {Vec3(1, 0, 0), axisFromAngles_deg(45, 30), axisFromAngles_deg(120, -60),
                       axisFromAngles_deg(-170, 85)};
  for (const Vec3& p : poses) {
    for (const Vec3& o : axes) {
      Mat66 J;
      const Vec6 a = model.amplitudes(p, o, cf, J);
      // Same value up to rounding (the two overloads order the powers of 1/d differently).
      EXPECT_LT((a - model.amplitudes(p, o, cf)).norm(), 1e-13);
      const double h = 1e-5;
      for (int k = 0; k < 6; ++k) {
        Vec3 pp = p, pm = p, op = o, om = o;
        if (k < 3) {
          pp[k] += h, pm[k] -= h;
        } else {
          op[k - 3] += h, om[k - 3] -= h;
        }
        const Vec6 fd = (model.amplitudes(pp, op, cf) - model.amplitudes(pm, om, cf)) / (2 * h);
        EXPECT_LT((J.col(k) - fd).norm(), 1e-7 * (1.0 + fd.norm()))
            << "column " << k << " at p=" << p.transpose() << " o=" << o.transpose();
      }
    }
  }
}

TEST(Ag500Model, SphericalJacobianMatchesCentralDifferences) {
  const Ag500Model model;
  const double deg = 3.14159265358979323846 / 180;
  const double angles[][2] = {{0, 0}, {45, 30}, {120, -60}, {-100, 80}};
  for (const auto& ang : angles) {
    const Vec3 p(30, -20, 10);
    const double phi = ang[0] * deg, theta = ang[1] * deg;
    const Mat65 J = model.jacobianSpherical(p, phi, theta);
    const double h = 1e-6;
    Eigen::Matrix<double, 5, 1> q;
    q << p, phi, theta;
    for (int k = 0; k < 5; ++k) {
      auto eval = [&](double d) {
        Eigen::Matrix<double, 5, 1> qq = q;
        qq[k] += d;
        return model.amplitudes(qq.head<3>(), axisFromAngles_rad(qq[3], qq[4]));
      };
      const Vec6 fd = (eval(h) - eval(-h)) / (2 * h);
      EXPECT_LT((J.col(k) - fd).norm(), 1e-6 * (1.0 + fd.norm())) << "column " << k;
    }
  }
}

TEST(Orientation, AnglesRoundTripInNormalisedRanges) {
  for (double phi = -175; phi <= 180; phi += 35) {
    for (double theta = -85; theta <= 85; theta += 17) {
      const auto a = anglesFromAxis_deg(axisFromAngles_deg(phi, theta));
      EXPECT_NEAR(a.phi_deg, phi, 1e-9);
      EXPECT_NEAR(a.theta_deg, theta, 1e-9);
    }
  }
  const auto back = anglesFromAxis_deg(Vec3(-1, 0, 0));
  EXPECT_DOUBLE_EQ(back.phi_deg, 180.0);  // -180 < phi <= 180
}

TEST(Orientation, UnsignedAngleTreatsOppositeAxesAsEqual) {
  const Vec3 a = axisFromAngles_deg(30, 20);
  EXPECT_NEAR(angleBetween_deg(a, -a), 180.0, 1e-9);
  EXPECT_NEAR(angleBetween_deg(a, -a, true), 0.0, 1e-9);
}

// Reads a headerless float32 LE file of `per_sample` values per sample.
std::vector<float> readFloats(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

TEST(Ag500Model, ReproducesTapadmResidualsOnTheRealDemoTrial) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.resi");
  const auto dir = test::sharedDataDir() / "ag500-tapadm-demo";
  const auto amp = readFloats(dir / "0001.amp");
  const auto pos = readFloats(dir / "0001.pos");
  const auto resi = readFloats(dir / "0001.resi");
  const std::size_t samples = amp.size() / 72;
  ASSERT_EQ(samples, 250u);
  ASSERT_EQ(pos.size(), samples * 84);
  ASSERT_EQ(resi.size(), amp.size());
  const Ag500Model model;
  int checked = 0;
  double worst = 0;
  for (std::size_t s = 0; s < samples; ++s) {
    const float* q = &pos[84 * s];  // channel 1: x y z phi theta rms extra
    if (q[6] != 1.0f) continue;     // TAPADM exit flag: 1 = converged
    const Vec3 p(q[0], q[1], q[2]);
    const Vec3 o = axisFromAngles_deg(q[3], q[4]);
    Vec6 expected;
    for (int t = 0; t < 6; ++t) expected[t] = amp[72 * s + t] - resi[72 * s + t];
    // TAPADM sometimes stores the antipodal axis: the model of the stored pose then has the
    // opposite sign of all six amplitudes (spec §4).
    const Vec6 a = model.amplitudes(p, o);
    const double err = std::min((a - expected).cwiseAbs().maxCoeff(), (a + expected).cwiseAbs().maxCoeff());
    worst = std::max(worst, err);
    ++checked;
  }
  EXPECT_GT(checked, 200);
  // Float32 storage of the pose (~1e-5 mm, ~1e-5 deg) bounds the agreement.
  EXPECT_LT(worst, 2e-5) << "over " << checked << " converged samples";
  std::printf("TAPADM demo channel 1: %d converged samples, worst abs(model - (measured - residual)) = %.3g\n",
              checked, worst);
}

}  // namespace
}  // namespace emalive::core
