// Registration of the demo maxilla, moved by known rigid transforms, back onto its own palate
// midline (the contour a palate trace of this speaker would give).
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "server/core/register/palate_registration.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "tests/register/register_test_support.hpp"

namespace emalive::core::registration {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using testing_register::demoPalateMidline;
using testing_register::rotationDeg;
using testing_register::toDouble;
using testing_register::transformed;

Isometry3d motion(double angle_deg, const Vector3d& axis, const Vector3d& t_mm) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = t_mm;
  return T;
}

struct Errors {
  double rotation_deg, translation_mm, max_palate_mm;
};

// E = T_head_mesh * T_move is the identity for a perfect fit. Its translation is the error at the
// head-frame origin (the upper incisor tip); max_palate_mm the largest displacement of a contour point.
Errors errorsOf(const PalateRegistration& r, const Isometry3d& T_move, const std::vector<Vector3d>& contour) {
  const Isometry3d E = r.T_head_mesh * T_move;
  double worst = 0;
  for (const Vector3d& c : contour) worst = std::max(worst, (E * c - c).norm());
  return {rotationDeg(E), E.translation().norm(), worst};
}

class DemoMaxilla : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maxilla_ = new rig::TriMesh(rig::assets::demoMaxilla());
    contour_ = new std::vector<Vector3d>(demoPalateMidline(*maxilla_));
  }
  static void TearDownTestSuite() {
    delete maxilla_;
    delete contour_;
  }
  PalateRegistration run(const Isometry3d& T_move, const std::vector<Vector3d>& contour,
                         const PalateRegistrationOptions& o = {}) {
    const rig::TriMesh moved = transformed(*maxilla_, T_move);
    return registerPalate(toDouble(moved.positions_mm), moved.triangles, contour, o);
  }
  static std::vector<Vector3d> noisy(double sigma_mm, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, sigma_mm);
    std::vector<Vector3d> out = *contour_;
    for (Vector3d& p : out) p += Vector3d(n(rng), n(rng), n(rng));
    return out;
  }
  static rig::TriMesh* maxilla_;
  static std::vector<Vector3d>* contour_;
};
rig::TriMesh* DemoMaxilla::maxilla_ = nullptr;
std::vector<Vector3d>* DemoMaxilla::contour_ = nullptr;

TEST_F(DemoMaxilla, MidlineContourCoversTheVault) {
  ASSERT_GE(contour_->size(), 30u);
  EXPECT_GT(contour_->front().z(), 8.0);   // anterior vault, behind the incisors
  EXPECT_GT(contour_->back().z(), 16.0);   // posterior vault high
}

TEST_F(DemoMaxilla, RecoversKnownTransforms) {
  // ~10 deg about oblique axes, ~10 mm translations; then scans that come upside down and
  // back to front (the multi-start must find them), with 0.1 mm noise on the contour.
  const std::vector<Isometry3d> moves = {
      motion(10.0, {0.3, 0.5, 0.8}, {8.0, -6.0, 5.0}),
      motion(-11.0, {1.0, -0.2, 0.3}, {-7.0, 4.0, -8.0}),
      motion(9.0, {0.0, 1.0, 0.1}, {5.0, 9.0, 3.0}),
      motion(180.0, {0.0, 0.0, 1.0}, {40.0, -20.0, 10.0}),
      motion(170.0, {1.0, 0.1, 0.0}, {-30.0, 15.0, 60.0}),
      motion(95.0, {0.2, 1.0, 0.4}, {100.0, 0.0, -50.0}),
  };
  for (std::size_t i = 0; i < moves.size(); ++i) {
    const std::vector<Vector3d> contour = noisy(0.1, 17 + static_cast<unsigned>(i));
    const PalateRegistration r = run(moves[i], contour);
    ASSERT_TRUE(r.ok()) << "move " << i << ": " << r.message;
    const Errors e = errorsOf(r, moves[i], *contour_);
    std::cout << "move " << i << ": rotation error " << e.rotation_deg << " deg, translation error "
              << e.translation_mm << " mm (max over contour " << e.max_palate_mm << " mm); residual rms "
              << r.fit.rms_mm << " median " << r.fit.median_mm << " max " << r.fit.max_mm << " mm, inliers "
              << r.fit.inliers << "/" << r.fit.points << ", " << r.starts << " starts, " << r.iterations
              << " iterations, region " << r.region_triangles << " triangles, mirror rms "
              << r.symmetry.mirror_rms_mm << " mm, arch width front " << r.arch.front_mm << " back " << r.arch.back_mm
              << " mm\n";
    EXPECT_LT(e.rotation_deg, 1.0) << "move " << i;
    EXPECT_FALSE(r.arch_reversed) << "move " << i;
    EXPECT_TRUE(r.warning.empty()) << "move " << i << ": " << r.warning;
    EXPECT_LT(e.translation_mm, 0.5) << "move " << i;
    EXPECT_LT(r.fit.rms_mm, 0.3) << "move " << i;
    EXPECT_EQ(r.fit.inliers, r.fit.points) << "move " << i;
  }
}

}  // namespace
}  // namespace emalive::core::registration

namespace emalive::core::registration {
namespace {

TEST_F(DemoMaxilla, RobustLossIgnoresOutlyingContourPoints) {
  // A quarter of the contour 4 mm below the palate (the tongue envelope where the tongue never
  // reached the palate): Tukey's weights drop them; plain least squares is pulled down.
  std::vector<Vector3d> contour = noisy(0.1, 5);
  for (std::size_t i = 0; i < contour.size(); i += 4) contour[i].z() -= 4.0;
  const Isometry3d move = motion(10.0, {0.3, 0.5, 0.8}, {8.0, -6.0, 5.0});
  const PalateRegistration robust = run(move, contour);
  ASSERT_TRUE(robust.ok()) << robust.message;
  const Errors e = errorsOf(robust, move, *contour_);
  PalateRegistrationOptions ls;
  ls.icp.loss = RobustLoss::LeastSquares;
  ls.min_inlier_fraction = 0.0;
  ls.max_rms_mm = 10.0;
  const PalateRegistration plain = run(move, contour, ls);
  const Errors e_ls = errorsOf(plain, move, *contour_);
  std::cout << "outliers: tukey rotation " << e.rotation_deg << " deg, translation " << e.translation_mm
            << " mm, inliers " << robust.fit.inliers << "/" << robust.fit.points << "; least squares rotation "
            << e_ls.rotation_deg << " deg, translation " << e_ls.translation_mm << " mm\n";
  EXPECT_LT(e.rotation_deg, 1.0);
  EXPECT_LT(e.translation_mm, 0.5);
  EXPECT_EQ(robust.fit.inliers, robust.fit.points - static_cast<int>((contour.size() + 3) / 4));
  EXPECT_GT(e_ls.translation_mm, e.translation_mm);
}

TEST_F(DemoMaxilla, ArchIsNarrowAtTheFront) {
  // The demo maxilla in its own (head) frame: incisors and canines in the front quarter of its x
  // range, molars in the back one. Turned about z by 180 deg (back to front, same x range once
  // shifted) the two quarters swap.
  const Eigen::Matrix3Xd v = toDouble(maxilla_->positions_mm);
  const ArchWidths right = archWidths(v, Isometry3d::Identity());
  const Isometry3d turn = motion(180.0, {0.0, 0.0, 1.0}, {-45.0, 0.0, 0.0});
  const ArchWidths turned = archWidths(v, turn);
  std::cout << "arch width front " << right.front_mm << " mm, back " << right.back_mm << " mm\n";
  EXPECT_FALSE(right.reversed());
  EXPECT_LT(right.front_mm, 0.9 * right.back_mm);  // an elliptic arch: clearly narrower, not by noise
  EXPECT_TRUE(turned.reversed());
  EXPECT_NEAR(turned.front_mm, right.back_mm, 1e-3);
  EXPECT_NEAR(turned.back_mm, right.front_mm, 1e-3);
}

TEST_F(DemoMaxilla, MirroredContourIsNotFittedBackToFront) {
  // The midline mirrored end for end (x -> x_front + x_back - x): it lies exactly on the maxilla
  // turned by 180 deg about z and shifted so that the arch spans the same x range (the incisors
  // stay at the origin, so the anterior-extent rule cannot tell). Ranked by residual alone that
  // perfect back-to-front fit wins; the arch rule must put a fit the right way round first.
  std::vector<Vector3d> mirrored = *contour_;
  const double x_sum = contour_->front().x() + contour_->back().x();
  for (Vector3d& p : mirrored) p.x() = x_sum - p.x();
  PalateRegistrationOptions by_residual;
  by_residual.rank_by_arch = false;
  const PalateRegistration r = run(Isometry3d::Identity(), mirrored), plain = run(Isometry3d::Identity(), mirrored, by_residual);
  std::cout << "mirrored contour: arch rule: rotation " << rotationDeg(r.T_head_mesh) << " deg, rms " << r.fit.rms_mm
            << " mm, widths " << r.arch.front_mm << " / " << r.arch.back_mm << " mm, ok " << r.ok() << " (" << r.message
            << "); residual only: rotation " << rotationDeg(plain.T_head_mesh) << " deg, rms " << plain.fit.rms_mm
            << " mm, front at x = " << plain.origin_distance_mm << " mm\n";
  EXPECT_FALSE(r.arch_reversed);
  EXPECT_TRUE(r.warning.empty()) << r.warning;
  EXPECT_LT(rotationDeg(r.T_head_mesh), 90.0);
  // Without the rule the back-to-front fit is found, near the origin: what the rule is for.
  EXPECT_GT(rotationDeg(plain.T_head_mesh), 170.0);
  EXPECT_LT(std::abs(plain.origin_distance_mm), 15.0);
}

TEST_F(DemoMaxilla, TooFewContourPointsFail) {
  const std::vector<Vector3d> few(contour_->begin(), contour_->begin() + 5);
  const PalateRegistration r = run(Isometry3d::Identity(), few);
  EXPECT_EQ(r.failure, RegistrationFailure::TooFewContourPoints);
  EXPECT_NE(r.message.find("5 points"), std::string::npos) << r.message;
}

TEST_F(DemoMaxilla, ContourOfAnotherShapeFailsWithTheResidual) {
  // A contour with a 3 mm ripple (period 8 mm) cannot lie on this smooth vault.
  std::vector<Vector3d> rippled = *contour_;
  for (Vector3d& p : rippled) p.z() += 3.0 * std::sin(p.x() * 2.0 * M_PI / 8.0);
  const PalateRegistration r = run(Isometry3d::Identity(), rippled);
  EXPECT_EQ(r.failure, RegistrationFailure::ResidualTooLarge) << r.message;
  EXPECT_NE(r.message.find("rms"), std::string::npos) << r.message;
}

TEST(PalateRegistration, MeshWithoutPalateRegionFails) {
  // Two boxes 40 mm apart (say, two molar blocks): nothing near the symmetry plane.
  rig::TriMesh m;
  m.positions_mm.resize(3, 16);
  m.triangles.resize(3, 24);
  const int quads[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}, {1, 5, 6, 2}, {2, 6, 7, 3}, {3, 7, 4, 0}};
  for (int b = 0; b < 2; ++b) {
    const float y0 = b == 0 ? -30.f : 20.f;
    for (int i = 0; i < 8; ++i)
      m.positions_mm.col(8 * b + i) << ((i & 1) ^ ((i >> 1) & 1) ? 10.f : 0.f), y0 + ((i >> 1) & 1 ? 10.f : 0.f),
          (i & 4 ? 10.f : 0.f);
    for (int q = 0; q < 6; ++q) {
      m.triangles.col(12 * b + 2 * q) << 8 * b + quads[q][0], 8 * b + quads[q][1], 8 * b + quads[q][2];
      m.triangles.col(12 * b + 2 * q + 1) << 8 * b + quads[q][0], 8 * b + quads[q][2], 8 * b + quads[q][3];
    }
  }
  std::vector<Vector3d> contour;
  for (int i = 0; i < 30; ++i) contour.push_back({-5.0 - i, 0.0, 10.0 + 0.2 * i});
  const PalateRegistration r = registerPalate(toDouble(m.positions_mm), m.triangles, contour);
  EXPECT_EQ(r.failure, RegistrationFailure::NoPalateRegion) << r.message;
  EXPECT_NE(r.message.find("symmetry"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace emalive::core::registration
