// The seed paper's rig evaluation on the real AG501 sweeps (tests/rig/ag501_eval_support.hpp,
// docs/rig-evaluation.md), with config/rigs/ag501-greek.json: as shipped (coil pins, joints at
// curve parameters) and as the paper's rig (no pins, Blender's joints). The paper reports a mean
// coil-vertex correlation of 0.95 (per axis 0.89-0.99); these are the figures our rig reaches,
// as floors a regression would break. Skipped without ../shared/data.
#include "server/core/rig/io/rig_file.hpp"
#include "tests/rig/ag501_eval_support.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

using namespace emalive;

namespace {

struct Loaded {
  core::rig::io::LoadedRig rig = core::rig::io::loadRigFile(path());
  Eigen::Matrix3d bind;
  Loaded() {
    for (int k = 0; k < 3; ++k)
      for (const auto& [name, p] : rig.file.rig.bind_pose_mm)
        if (name == test::ag501::kCoils[k]) bind.col(k) = p;
  }
  static std::string path() { return (test::sourceDir() / "config/rigs/ag501-greek.json").string(); }
};

// The paper's rig: joints at arc-length fractions as Blender, no coil pins.
struct Variant {
  bool curve_parameter_joints = false;
  bool pins = false;
};
constexpr Variant kShipped{true, true};  // config/rigs/ag501-greek.json as it is

test::ag501::SweepFigures evaluate(const char* sweep_name, Variant v = {}) {
  static const Loaded loaded;
  core::rig::io::LoadedRig file = loaded.rig;
  EXPECT_TRUE(file.file.rig.chain.curve_parameter_joints == kShipped.curve_parameter_joints &&
              file.file.rig.pins.enabled == kShipped.pins)
      << "ag501-greek.json changed: update kShipped";
  file.file.rig.chain.curve_parameter_joints = v.curve_parameter_joints;
  file.file.rig.pins.enabled = v.pins;
  core::rig::Rig rig = core::rig::io::makeRig(file, Loaded::path());
  const test::ag501::Sweep sweep =
      test::ag501::readHeadCorrectedSweep((test::sharedDataDir() / "ag501-greek" / sweep_name).string());
  EXPECT_EQ(sweep.unfitted, 0);
  return test::ag501::evaluateSweep(rig, sweep, loaded.bind);
}

void expectPaperLevelOrBetter(const test::ag501::SweepFigures& f, std::size_t samples) {
  EXPECT_EQ(static_cast<std::size_t>(f.samples), samples);  // every sample has all three coils
  EXPECT_GE(f.meanR(false), 0.98);                           // paper: 0.95
  EXPECT_GE(f.meanR(true), 0.98);
  double offset = 0;
  for (const auto& c : f.coils) {
    SCOPED_TRACE(c.coil);
    EXPECT_GE(c.nearest.r[0], 0.985);  // anterior-posterior
    EXPECT_GE(c.nearest.r[2], 0.975);  // vertical
    EXPECT_GE(c.nearest.r[1], 0.94);   // lateral: 3.4-5.8 mm of motion only
    EXPECT_LT(c.nearest.bind_gap_mm, 1.5);    // the coil lies on the surface after registration
    EXPECT_LT(c.attached.bind_gap_mm, 1.2);
    EXPECT_LT(c.nearest.mean_tracking_mm, 1.7);
    EXPECT_LT(c.nearest.max_tracking_mm, 4.0);
    EXPECT_LT(c.nearest.mean_offset_mm, 1.7);
    offset += c.nearest.mean_offset_mm / 3;
  }
  EXPECT_LT(offset, 1.5);
}

}  // namespace

// The shipped rig: the surface is pinned to the coils, so what is left of the offset is the
// distance from the coil to the nearest vertex of the 3 k-vertex mesh; the pins' own work (how
// far the rig alone is from the coils) must stay moderate.
void expectPinnedSurfaceOnTheCoils(const test::ag501::SweepFigures& f) {
  double offset = 0;
  for (const auto& c : f.coils) {
    SCOPED_TRACE(c.coil);
    for (double r : c.nearest.r) EXPECT_GE(r, 0.998);
    EXPECT_LT(c.attached.mean_offset_mm, 0.15);  // the anchor is on the coil
    EXPECT_LT(c.attached.max_tracking_mm, 0.5);
    EXPECT_LT(c.nearest.bind_gap_mm, 1.0);       // mesh sampling
    EXPECT_LT(c.nearest.max_tracking_mm, 0.8);
    offset += c.nearest.mean_offset_mm / 3;
  }
  EXPECT_LT(offset, 1.0);  // the target
  EXPECT_LT(f.mean_pin_correction_mm, 2.0);
  EXPECT_LT(f.max_pin_correction_mm, 4.0);
}

TEST(Ag501Eval, ShippedRigPutsTheSurfaceOnTheCoils) {
  for (const char* name : {"0021.pos", "0022.pos"}) {
    EMALIVE_REQUIRE_SHARED_FILE(std::string("ag501-greek/") + name);
    SCOPED_TRACE(name);
    const auto f = evaluate(name, kShipped);
    expectPinnedSurfaceOnTheCoils(f);
    EXPECT_GT(f.mean_pin_correction_mm, 0.3);  // the pins do work: the rig alone is ~1 mm off
  }
}

TEST(Ag501Eval, Sweep0021TracksTheCoilsBetterThanThePaper) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  expectPaperLevelOrBetter(evaluate("0021.pos"), 5021);
}

TEST(Ag501Eval, Sweep0022TracksTheCoilsBetterThanThePaper) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0022.pos");
  expectPaperLevelOrBetter(evaluate("0022.pos"), 4740);
}

TEST(Ag501Eval, TheDefaultMngu0HookLayoutWithRenamedCoilsTracksWorse) {
  // The same evaluation with the default rig's hooks (laid out for mngu0's coil spacing, root
  // fixed): the back coils lag when the tongue advances, which is what the ag501 rig fixes.
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  core::rig::io::LoadedRig mngu0 = core::rig::io::loadRigFile(test::sourceDir() / "config/rigs/mngu0.json");
  core::rig::RigDescription& d = mngu0.file.rig;
  const std::map<std::string, std::string> rename{{"T1", "TT"}, {"T2", "TD"}, {"T3", "TB"}};
  for (auto& h : d.hooks) h.sensor = rename.at(h.sensor);
  d.jaw.sensor.clear();
  d.pins.enabled = false;  // the paper's rig: hooks, spline IK and envelopes only
  Eigen::Matrix3d bind;
  std::vector<std::pair<std::string, Eigen::Vector3d>> pose;
  for (const auto& [name, p] : d.bind_pose_mm)
    if (rename.count(name)) pose.emplace_back(rename.at(name), p);
  d.bind_pose_mm = pose;
  for (int k = 0; k < 3; ++k)
    for (const auto& [name, p] : pose)
      if (name == test::ag501::kCoils[k]) bind.col(k) = p;
  core::rig::Rig rig = core::rig::io::makeRig(mngu0, "mngu0.json");
  const auto f = test::ag501::evaluateSweep(
      rig, test::ag501::readHeadCorrectedSweep((test::sharedDataDir() / "ag501-greek/0021.pos").string()), bind);
  EXPECT_LT(f.meanR(false), 0.95);
  EXPECT_GT(f.coils[2].nearest.mean_tracking_mm, 3.0);  // TB lags
  EXPECT_LT(f.meanR(false), evaluate("0021.pos").meanR(false));
}

TEST(Ag501Eval, JointsAtCurveParametersTrackTheBackCoilsCloser) {
  // ChainSettings::curve_parameter_joints (not Blender): a stretch between two coils no longer
  // shifts the joints under the others.
  for (const char* name : {"0021.pos", "0022.pos"}) {
    EMALIVE_REQUIRE_SHARED_FILE(std::string("ag501-greek/") + name);
    SCOPED_TRACE(name);
    const auto blender = evaluate(name, {false, false});
    const auto f = evaluate(name, {true, false});
    EXPECT_GE(f.meanR(false), 0.985);
    EXPECT_GT(f.meanR(false), blender.meanR(false));
    double offset = 0, attached = 0;
    for (const auto& c : f.coils) {
      SCOPED_TRACE(c.coil);
      EXPECT_GE(c.nearest.r[0], 0.99);
      EXPECT_GE(c.nearest.r[2], 0.99);
      EXPECT_LT(c.nearest.mean_tracking_mm, 1.25);
      EXPECT_LT(c.nearest.max_tracking_mm, 2.6);
      offset += c.nearest.mean_offset_mm / 3;
      attached += c.attached.mean_offset_mm / 3;
    }
    EXPECT_LT(offset, 1.25);
    EXPECT_LT(attached, 1.1);
  }
}
