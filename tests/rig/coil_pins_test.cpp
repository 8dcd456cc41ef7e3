// Coil pins (server/core/rig/coil_pins): the skinned tongue passes through the pinned coils,
// the correction is local and smooth, the bind-time gap is closed up to snap_mm, and the rig
// file section is validated.
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/coil_pins.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/rig_error.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace emalive;
using namespace emalive::core::rig;

namespace {

// A flat 40 × 40 mm sheet in z = 0 (1 mm grid), normals +z.
TriMesh sheet() {
  const int n = 41;
  TriMesh m;
  m.positions_mm.resize(3, n * n);
  m.normals.resize(3, n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.positions_mm.col(j * n + i) << float(i - 20), float(j - 20), 0.0f;
      m.normals.col(j * n + i) << 0.0f, 0.0f, 1.0f;
    }
  m.triangles.resize(3, 2 * (n - 1) * (n - 1));
  int t = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.col(t++) << a, b, d;
      m.triangles.col(t++) << a, d, c;
    }
  return m;
}

}  // namespace

TEST(CoilPins, AnchorsLandOnTheirTargetsAndFarVerticesStayAsSkinned) {
  const TriMesh rest = sheet();
  Eigen::Matrix3Xd bind(3, 2);
  bind.col(0) << -5.3, 0.4, 0.0;  // on the surface
  bind.col(1) << 6.2, -1.7, 0.0;
  CoilPins pins(rest, {0, 1}, bind, {10.0, 2.0});
  ASSERT_EQ(pins.pins().size(), 2u);
  EXPECT_NEAR(pins.pins()[0].bind_gap_mm, 0.0, 1e-9);

  // "Skinning" moved the sheet by 1 mm in x; the coils moved up by 2 and 1 mm.
  Eigen::Matrix3Xf pos = rest.positions_mm, normals = rest.normals;
  pos.row(0).array() += 1.0f;
  const Eigen::Matrix3Xf skinned = pos;
  Eigen::Matrix3Xd coils = bind;
  coils(2, 0) += 2.0;
  coils(2, 1) += 1.0;
  const PinStats stats = pins.apply(coils, pos, normals);
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector3d anchor = pins.pins()[j].anchor.on(pos);
    EXPECT_LT((anchor - coils.col(j)).norm(), 1e-4) << "pin " << j;
  }
  EXPECT_NEAR(stats.max_correction_mm, std::sqrt(1.0 + 4.0), 1e-5);
  int untouched = 0;
  for (int v = 0; v < rest.vertexCount(); ++v) {
    const Eigen::Vector3d x = rest.positions_mm.col(v).cast<double>();
    const double d = std::min((x - bind.col(0)).norm(), (x - bind.col(1)).norm());
    if (d >= 10.0) {
      ASSERT_EQ(pos.col(v), skinned.col(v)) << "vertex " << v << " beyond the radius moved";
      ASSERT_EQ(normals.col(v), rest.normals.col(v));
      ++untouched;
    }
  }
  EXPECT_GT(untouched, 1000);
  EXPECT_EQ(pins.touchedVertexCount(), rest.vertexCount() - untouched);
}

TEST(CoilPins, NormalsFollowTheBump) {
  // One pin lifting the sheet: the surface becomes a smooth bump; its normals must match the
  // bump's true normals (from the mesh) to first order, and tilt away from the pin.
  const TriMesh rest = sheet();
  Eigen::Matrix3Xd bind(3, 1);
  bind.col(0) << 0.0, 0.0, 0.0;
  CoilPins pins(rest, {0}, bind, {12.0, 0.0});
  Eigen::Matrix3Xf pos = rest.positions_mm, normals = rest.normals;
  Eigen::Matrix3Xd coils = bind;
  coils(2, 0) = 0.5;  // small: first order holds
  pins.apply(coils, pos, normals);
  const Eigen::Matrix3Xf exact = vertexNormals(pos, rest.triangles);
  double worst_deg = 0;
  for (int v = 0; v < rest.vertexCount(); ++v) {
    const Eigen::Vector2f xy = rest.positions_mm.col(v).head<2>();
    if (xy.cwiseAbs().maxCoeff() > 18.0f) continue;  // the sheet's rim has one-sided normals
    const double c = std::clamp<double>(normals.col(v).dot(exact.col(v)), -1.0, 1.0);
    worst_deg = std::max(worst_deg, std::acos(c) * 180.0 / M_PI);
  }
  EXPECT_LT(worst_deg, 0.5);
  const int side = 20 * 41 + 26;  // (6, 0): on the bump's flank, +x side
  EXPECT_GT(normals(0, side), 0.02f);  // tilted away from the pin (outward, +x)
}

TEST(CoilPins, SnapClosesTheBindGapUpToSnapMm) {
  const TriMesh rest = sheet();
  Eigen::Matrix3Xd bind(3, 2);
  bind.col(0) << -8.0, 0.0, 1.5;  // 1.5 mm above: closed completely
  bind.col(1) << 8.0, 0.0, 5.0;   // 5 mm above: 2 mm closed, 3 mm kept
  CoilPins pins(rest, {0, 1}, bind, {10.0, 2.0});
  EXPECT_NEAR(pins.pins()[0].bind_gap_mm, 1.5, 1e-6);
  EXPECT_NEAR(pins.pins()[0].kept_gap_mm.norm(), 0.0, 1e-12);
  EXPECT_NEAR(pins.pins()[1].kept_gap_mm.z(), 3.0, 1e-6);
  Eigen::Matrix3Xf pos = rest.positions_mm, normals = rest.normals;
  pins.apply(bind, pos, normals);
  EXPECT_NEAR(pins.pins()[0].anchor.on(pos).z(), 1.5, 1e-4);
  EXPECT_NEAR(pins.pins()[1].anchor.on(pos).z(), 2.0, 1e-4);
}

TEST(CoilPins, CoincidingAnchorsShareTheirMeanResidual) {
  const TriMesh rest = sheet();
  Eigen::Matrix3Xd bind(3, 2);
  bind.col(0) << 0.0, 0.0, 0.0;
  bind.col(1) << 0.0, 0.0, 0.0;
  CoilPins pins(rest, {0, 1}, bind, {10.0, 0.0});
  Eigen::Matrix3Xf pos = rest.positions_mm, normals = rest.normals;
  Eigen::Matrix3Xd coils = bind;
  coils(2, 0) = 1.0;
  coils(2, 1) = 3.0;
  pins.apply(coils, pos, normals);
  EXPECT_NEAR(pins.pins()[0].anchor.on(pos).z(), 2.0, 1e-4);
  EXPECT_TRUE(pos.allFinite());
  EXPECT_TRUE(normals.allFinite());
}

TEST(CoilPins, BadSettingsAreRejected) {
  const TriMesh rest = sheet();
  const Eigen::Matrix3Xd bind = Eigen::Matrix3Xd::Zero(3, 1);
  EXPECT_THROW(CoilPins(rest, {0}, bind, {0.0, 1.0}), RigError);
  EXPECT_THROW(CoilPins(rest, {0}, bind, {10.0, -1.0}), RigError);
  EXPECT_THROW(CoilPins(TriMesh{}, {0}, bind, {10.0, 1.0}), RigError);
}

TEST(CoilPins, RigWithPinsPassesThroughTheDemoCoils) {
  assets::DemoAssets a = assets::makeDemoAssets();
  a.rig.pins.enabled = true;
  Rig rig(a.rig, a.tongue);
  ASSERT_NE(rig.pins(), nullptr);
  EXPECT_EQ(rig.pins()->pins().size(), 3u);  // T1..T3, not the jaw coil
  RigFrame f = rig.makeFrame();
  Eigen::Matrix3Xd c = rig.bindPose();
  for (int s = 0; s < 3; ++s) c.col(s) += Eigen::Vector3d(1.5 * s, 0.8, 3.0 - s);
  rig.evaluate(c, f);
  EXPECT_GT(f.pin_max_correction_mm, 0.1f);  // the rig alone misses the coils a little
  for (const Pin& p : rig.pins()->pins()) {
    const Eigen::Vector3d target = c.col(p.slot) - p.kept_gap_mm;
    EXPECT_LT((p.anchor.on(f.tongue_pos_mm) - target).norm(), 1e-3) << rig.sensorNames()[p.slot];
  }
  // Without pins the same frame misses them.
  a.rig.pins.enabled = false;
  Rig plain(a.rig, a.tongue);
  RigFrame g = plain.makeFrame();
  plain.evaluate(c, g);
  EXPECT_EQ(plain.pins(), nullptr);
  EXPECT_EQ(g.pin_max_correction_mm, 0.0f);
}

TEST(CoilPins, RigFileSectionIsValidatedAndRoundTrips) {
  const std::string src = (test::sourceDir() / "config/rigs/ag501-greek.json").string();
  io::LoadedRig loaded = io::loadRigFile(src);
  EXPECT_TRUE(loaded.file.rig.pins.enabled);
  EXPECT_DOUBLE_EQ(loaded.file.rig.pins.radius_mm, 20.0);
  core::rig::RigDescription d = loaded.file.rig;
  d.pins.sensors = {"TD"};
  EXPECT_EQ(d.validate(), "");
  d.pins.sensors = {"TD", "jaw"};
  EXPECT_EQ(d.validate(), "pins.sensors[1]: \"jaw\" is not a hook sensor");
  d.pins.sensors = {"TD", "TD"};
  EXPECT_EQ(d.validate(), "pins.sensors[1]: \"TD\" listed twice");
  d.pins.sensors.clear();
  d.pins.radius_mm = 0;
  EXPECT_EQ(d.validate(), "pins.radius_mm: must be in (0, 200]");

  // A wrong key or type in the file names the field; the section round-trips.
  std::ifstream in(src);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto bad = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    try {
      io::parseRigFile(t, "bad.json");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(bad("\"snap_mm\": 2.0", "\"snap\": 2.0").find("pins"), std::string::npos);
  EXPECT_NE(bad("\"radius_mm\": 20.0", "\"radius_mm\": \"big\"").find("pins.radius_mm"), std::string::npos);
  io::RigFile copy = loaded.file;
  copy.rig.pins.sensors = {"TT", "TB"};
  copy.rig.pins.snap_mm = 1.25;
  const io::RigFile back = io::parseRigFile(io::writeRigFile(copy), "back.json");
  EXPECT_TRUE(back.rig.pins.enabled);
  EXPECT_DOUBLE_EQ(back.rig.pins.snap_mm, 1.25);
  EXPECT_EQ(back.rig.pins.sensors, copy.rig.pins.sensors);
  copy.rig.pins.enabled = false;
  EXPECT_FALSE(io::parseRigFile(io::writeRigFile(copy), "off.json").rig.pins.enabled);
}
