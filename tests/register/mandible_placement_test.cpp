// Mandible placement: in occlusion with the maxilla, opened about the hinge to the jaw coil.
#include <gtest/gtest.h>

#include "server/core/register/mandible_placement.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "tests/register/register_test_support.hpp"

namespace emalive::core::registration {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Isometry3d hinge(double angle_deg, const Vector3d& pivot, const Vector3d& axis) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = pivot - T.linear() * pivot;
  return T;
}

class DemoMandible : public ::testing::Test {
 protected:
  void SetUp() override {
    assets_ = rig::assets::makeDemoAssets();
    for (const auto& [name, p] : assets_.rig.bind_pose_mm)
      if (name == "jaw") coil_ = p;
    vertices_ = assets_.mandible.positions_mm.cast<double>();
  }
  rig::assets::DemoAssets assets_;
  Vector3d coil_ = Vector3d::Zero();
  Eigen::Matrix3Xd vertices_;
};

TEST_F(DemoMandible, BindPoseCoilKeepsTheDemoMandibleWhereItIs) {
  // The demo rig's jaw coil sits on the demo mandible's labial face, at the default offset.
  const MandiblePlacement p = placeMandible(vertices_, Isometry3d::Identity(), coil_, assets_.rig.jaw.pivot_mm,
                                            assets_.rig.jaw.axis);
  ASSERT_TRUE(p.found_edge);
  EXPECT_NEAR(p.incisal_edge_mm.z(), 1.5, 0.3);  // lower incisal edges 1.5 mm above the uppers' (overbite)
  EXPECT_LT(std::abs(p.hinge_angle_deg), 0.3);
  EXPECT_LT(p.coil_residual_mm, 0.3);
}

TEST_F(DemoMandible, OpensToTheJawCoilFromAScanFrame) {
  // The scan comes in its own frame (the maxilla's registration maps it back); the jaw coil is
  // 9 deg open about the hinge: the mandible must land on the opened demo mandible.
  const Vector3d pivot = assets_.rig.jaw.pivot_mm, axis = assets_.rig.jaw.axis;
  const Isometry3d open = hinge(9.0, pivot, axis);
  Isometry3d scan = Isometry3d::Identity();
  scan.linear() = Eigen::AngleAxisd(0.4, Vector3d(0.2, 0.9, 0.3).normalized()).toRotationMatrix();
  scan.translation() = Vector3d(12, -30, 7);
  const Eigen::Matrix3Xd in_scan = scan * vertices_;
  const MandiblePlacement p = placeMandible(in_scan, scan.inverse(), open * coil_, pivot, axis);
  ASSERT_TRUE(p.found_edge);
  EXPECT_NEAR(p.hinge_angle_deg, 9.0, 0.5);
  EXPECT_LT(p.coil_residual_mm, 0.3);
  const Eigen::Matrix3Xd placed = p.T_head_mesh * in_scan, expected = open * vertices_;
  EXPECT_LT((placed - expected).colwise().norm().maxCoeff(), 0.1 * 120.0 * M_PI / 180.0);  // 0.1 deg at 120 mm
}

TEST_F(DemoMandible, WithoutAJawCoilItStaysInOcclusion) {
  const MandiblePlacement p = placeMandible(vertices_, Isometry3d::Identity(), std::nullopt, assets_.rig.jaw.pivot_mm,
                                            assets_.rig.jaw.axis);
  EXPECT_TRUE(p.T_head_mesh.isApprox(Isometry3d::Identity()));
  EXPECT_EQ(p.hinge_angle_deg, 0.0);
}

}  // namespace
}  // namespace emalive::core::registration
