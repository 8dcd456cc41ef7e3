// BVH: EMA-convention writer (multi-root and three.js-compatible single root), shortest-arc
// rotations, the reader (several ROOTs, any case, any rotation order), round trips, bad input.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "protocol/formats/bvh.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "tests/protocol/formats_test_util.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using protocol::PosRecord;
using protocol::PosStreamReader;
using protocol::PosStreamWriter;
using protocol::SweepFormat;
using protocol::SweepHeader;

using Vec = std::array<double, 3>;
using Mat = std::array<Vec, 3>;

Mat mul(const Mat& a, const Mat& b) {
  Mat m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
  return m;
}
Mat rot(int axis, double deg) {
  double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
  if (axis == 0) return Mat{Vec{1, 0, 0}, Vec{0, c, -s}, Vec{0, s, c}};
  if (axis == 1) return Mat{Vec{c, 0, s}, Vec{0, 1, 0}, Vec{-s, 0, c}};
  return Mat{Vec{c, -s, 0}, Vec{s, c, 0}, Vec{0, 0, 1}};
}
Vec applyTo(const Mat& m, const Vec& v) {
  return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
          m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

TEST(Bvh, RotationIsTheShortestArcFromTheEndSiteOntoTheCoilAxis) {
  const Vec e{0, 0, -1};
  for (int i = 0; i < 200; ++i) {
    PosRecord r = syntheticRecord(i * 3, i % 5);
    Vec o = axisOf(r.phi_deg, r.theta_deg);
    Vec a = protocol::shortestArcEulerXyzDeg(e, o);
    Mat R = mul(mul(rot(0, a[0]), rot(1, a[1])), rot(2, a[2]));  // channel order X, Y, Z
    Vec got = applyTo(R, e);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], o[k], 1e-12);
    // Shortest arc: rotation angle = angle between e and o (trace = 1 + 2 cos angle) ...
    double cos_eo = e[0] * o[0] + e[1] * o[1] + e[2] * o[2];
    EXPECT_NEAR((R[0][0] + R[1][1] + R[2][2] - 1) / 2, cos_eo, 1e-12);
    // ... about an axis perpendicular to e: R leaves e x o fixed.
    Vec n{e[1] * o[2] - e[2] * o[1], e[2] * o[0] - e[0] * o[2], e[0] * o[1] - e[1] * o[0]};
    Vec rn = applyTo(R, n);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rn[k], n[k], 1e-12);
  }
  // Antiparallel and parallel axes.
  Vec a = protocol::shortestArcEulerXyzDeg(e, {0, 0, 1});
  Mat R = mul(mul(rot(0, a[0]), rot(1, a[1])), rot(2, a[2]));
  EXPECT_NEAR(applyTo(R, e)[2], 1.0, 1e-12);
  Vec z = protocol::shortestArcEulerXyzDeg(e, e);
  for (double v : z) EXPECT_NEAR(v, 0.0, 1e-12);
}

TEST(Bvh, HeaderTextAndMotionLineFollowTheEmaConvention) {
  SweepHeader h;
  h.channels = 2;
  h.rate_hz = 200;
  h.channel_names = {"T T", "T T"};
  auto layout = protocol::bvhLayoutFor(h);
  EXPECT_EQ(layout.names, (std::vector<std::string>{"T_T", "T_T_2"}));
  std::string text = protocol::bvhHeaderText(layout);
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT T_T\n{\n\tOFFSET 0 0 0\n", 0), 0u) << text;
  EXPECT_NE(text.find("\tCHANNELS 6 XPosition YPosition ZPosition XRotation YRotation ZRotation\n"), std::string::npos);
  EXPECT_NE(text.find("\tEnd Site\n\t{\n\t\tOFFSET 0 0 -1\n\t}\n"), std::string::npos);
  EXPECT_NE(text.find("ROOT T_T_2\n"), std::string::npos);
  const std::string tail = "}\nMOTION\nFrames: 0\nFrame Time: 0.005\n";
  EXPECT_EQ(text.substr(text.size() - tail.size()), tail);
  PosRecord recs[2] = {{1.5f, -2, 3, 0, -90, 1, 0}, {NAN, NAN, NAN, NAN, NAN, NAN, NAN}};
  // theta = -90: the coil axis is the End Site axis, no rotation.
  EXPECT_EQ(protocol::bvhMotionLine(layout, recs), "1.5 -2 3 0 0 0 nan nan nan nan nan nan\n");

  layout.single_root = true;
  text = protocol::bvhHeaderText(layout, 7);
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT EMA\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n\tJOINT T_T\n\t{\n", 0), 0u) << text;
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"), std::string::npos);
  EXPECT_NE(text.find("MOTION\nFrames: 7\n"), std::string::npos);
}

std::vector<PosRecord> writeBvh(const std::string& path, bool single, int samples) {
  SweepHeader h;
  h.format = SweepFormat::Bvh;
  h.channels = 4;
  h.rate_hz = 250;
  h.channel_names = {"TT", "TB", "UL", "LL"};
  protocol::PosWriteOptions o;
  o.bvh_single_root = single;
  PosStreamWriter w(path, h, o);
  std::vector<PosRecord> all;
  for (int s = 0; s < samples; ++s) {
    std::vector<PosRecord> f;
    for (int c = 0; c < 4; ++c) f.push_back(syntheticRecord(s, c));
    if (s == 2) f[3].x_mm = std::nanf("");
    w.write(f.data());
    all.insert(all.end(), f.begin(), f.end());
  }
  w.close();
  return all;
}

TEST(Bvh, PosToBvhToPosGivesTheSamePositionsAndAxes) {
  TempDir dir;
  for (bool single : {false, true}) {
    std::string path = (dir / (single ? "s.bvh" : "m.bvh")).string();
    auto want = writeBvh(path, single, 60);
    std::string text = readBytes(path);
    EXPECT_NE(text.find("Frames: 0000000060\n"), std::string::npos);  // patched at close
    PosStreamReader r(path);
    EXPECT_EQ(r.header().format, SweepFormat::Bvh);
    EXPECT_EQ(r.header().channels, 4);
    EXPECT_EQ(r.header().rate_hz, 250);
    EXPECT_EQ(r.header().samples.value_or(0), 60u);
    EXPECT_EQ(r.header().channel_names, (std::vector<std::string>{"TT", "TB", "UL", "LL"}));
    std::vector<PosRecord> f(4);
    for (int s = 0; s < 60; ++s) {
      ASSERT_TRUE(r.next(f.data()));
      for (int c = 0; c < 4; ++c) {
        const PosRecord& w = want[4 * s + c];
        if (std::isnan(w.x_mm)) {
          EXPECT_TRUE(std::isnan(f[c].x_mm));
        } else {
          EXPECT_EQ(f[c].x_mm, w.x_mm);
        }
        EXPECT_EQ(f[c].y_mm, w.y_mm);
        EXPECT_EQ(f[c].z_mm, w.z_mm);
        Vec a = axisOf(f[c].phi_deg, f[c].theta_deg), b = axisOf(w.phi_deg, w.theta_deg);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 2e-6) << "sample " << s << " coil " << c;
      }
    }
    EXPECT_FALSE(r.next(f.data()));
  }
}

TEST(Bvh, ReaderHandlesSeveralRootsAnyCaseAndAnyRotationOrder) {
  TempDir dir;
  // Coil A: root with lower-case channels in Z X Y order; coil B: joint under a rotated parent.
  std::string text =
      "hierarchy\nroot A\n{\n  offset 1 2 3\n  channels 6 zrotation xrotation yrotation xposition yposition zposition\n"
      "  end site\n  {\n    offset 0 2 0\n  }\n}\nROOT P\n{\n OFFSET 10 0 0\n CHANNELS 1 Zrotation\n"
      " JOINT B\n {\n  OFFSET 5 0 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.004\n30 40 50 0.5 0.25 -1 90\n";
  writeBytes(dir / "x.bvh", text);
  PosStreamReader r((dir / "x.bvh").string());
  EXPECT_EQ(r.header().channels, 2);
  EXPECT_EQ(r.header().rate_hz, 250);
  EXPECT_EQ(*protocol::findKey(r.header(), "Roots"), "2");
  std::vector<PosRecord> f(2);
  ASSERT_TRUE(r.next(f.data()));
  Mat R = mul(mul(rot(2, 30), rot(0, 40)), rot(1, 50));
  Vec o = applyTo(R, {0, 1, 0});
  EXPECT_NEAR(f[0].x_mm, 1.5, 1e-6);
  EXPECT_NEAR(f[0].y_mm, 2.25, 1e-6);
  EXPECT_NEAR(f[0].z_mm, 2, 1e-6);
  Vec a = axisOf(f[0].phi_deg, f[0].theta_deg);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], o[k], 1e-6);
  // B: parent at (10,0,0) rotated 90 deg about z: B's offset (5,0,0) -> (10,5,0), axis x -> y.
  EXPECT_NEAR(f[1].x_mm, 10, 1e-5);
  EXPECT_NEAR(f[1].y_mm, 5, 1e-5);
  EXPECT_NEAR(f[1].phi_deg, 90, 1e-5);
  EXPECT_NEAR(f[1].theta_deg, 0, 1e-5);
  EXPECT_FALSE(r.next(f.data()));
}

TEST(Bvh, RealSweepRoundTripsThroughBvh) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0022.pos");
  TempDir dir;
  PosStreamReader pos((sharedDataDir() / "ag501-greek/0022.pos").string());
  SweepHeader h = pos.header();
  h.format = SweepFormat::Bvh;
  {
    PosStreamWriter w((dir / "r.bvh").string(), h);
    std::vector<PosRecord> f(16);
    while (pos.next(f.data())) w.write(f.data());
  }
  PosStreamReader a((sharedDataDir() / "ag501-greek/0022.pos").string());
  PosStreamReader b((dir / "r.bvh").string());
  EXPECT_EQ(b.header().channels, 16);
  EXPECT_EQ(b.header().samples, a.header().samples);
  std::vector<PosRecord> fa(16), fb(16);
  double worst = 0;
  while (a.next(fa.data())) {
    ASSERT_TRUE(b.next(fb.data()));
    for (int c = 0; c < 8; ++c) {
      ASSERT_EQ(fb[c].x_mm, fa[c].x_mm);
      ASSERT_EQ(fb[c].z_mm, fa[c].z_mm);
      Vec u = axisOf(fa[c].phi_deg, fa[c].theta_deg), v = axisOf(fb[c].phi_deg, fb[c].theta_deg);
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(u[k] - v[k]));
    }
  }
  EXPECT_LT(worst, 2e-6);
}

TEST(Bvh, BadInputNamesTheLine) {
  TempDir dir;
  std::string head = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\nOFFSET 0 0 -1\n}\n}\n";
  auto readAll = [&](const std::string& name, const std::string& text) {
    writeBytes(dir / name, text);
    return [&dir, name] {
      PosStreamReader r((dir / name).string());
      std::vector<PosRecord> f(r.header().channels);
      while (r.next(f.data())) {
      }
    };
  };
  expectFormatError(readAll("a.bvh", head + "MOTION\nFrames: 2\nFrame Time: 0.005\n1 2 3\n1 2\n"),
                    {"line 15", "3 values", "found 2 values"});
  expectFormatError(readAll("b.bvh", head + "MOTION\nFrames: 2\nFrame Time: 0.005\n1 2 3\n"), {"line 15", "2 motion lines"});
  expectFormatError(readAll("c.bvh", head + "MOTION\nFrames: 1\nFrame Time: 0.005\n1 x 3\n"), {"line 14", "column 2", "'x'"});
  expectFormatError(readAll("d.bvh", head), {"MOTION"});
  expectFormatError(readAll("e.bvh", head + "MOTION\nFrames: -1\nFrame Time: 0.005\n"), {"line 12", "Frames: N"});
  expectFormatError(readAll("f.bvh", head + "MOTION\nFrames: 1\nFrame Time: 0\n"), {"line 13", "Frame Time"});
  // Issue 14: a Frame Time of 1e+308 (from a header rate of 1e-308) or 1e-300 is no animation.
  expectFormatError(readAll("f2.bvh", head + "MOTION\nFrames: 1\nFrame Time: 1e+308\n1 2 3\n"), {"line 13", "0.1 Hz to 100 kHz"});
  expectFormatError(readAll("f3.bvh", head + "MOTION\nFrames: 1\nFrame Time: 1e-300\n1 2 3\n"), {"line 13", "0.1 Hz to 100 kHz"});
  expectFormatError(readAll("g.bvh", "HIERARCHY\nROOT A\n{\nOFFSET 0 0\nCHANNELS 0\n}\nMOTION\n"), {"line 5", "OFFSET number"});
  expectFormatError(readAll("h.bvh", "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\nMOTION\n"),
                    {"line 5", "'Wrotation'"});
  expectFormatError(readAll("i.bvh", "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n"),
                    {"End Site"});
  expectFormatError(readAll("j.bvh", head + "MOTION\nFrames: 1\nFrame Time: 0.005\n1 2 inf\n"), {"line 14", "Inf"});
  std::string deep = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 0; i < 100; ++i) deep += "JOINT j\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  expectFormatError(readAll("k.bvh", deep + "MOTION\n"), {"64 levels"});
}

}  // namespace
}  // namespace emalive::test

namespace emalive::test {
namespace {

// Cross-check with the real three.js BVHLoader: runs when EMALIVE_THREE_DIR, else web-client/,
// has node_modules/three (the viewer's pinned three.js, installed by the test command) and
// `node` is on the PATH.
TEST(Bvh, ThreeJsBvhLoaderLoadsTheSingleRootVariant) {
  const char* env = std::getenv("EMALIVE_THREE_DIR");
  const std::string three_dir = env && *env ? env : (sourceDir() / "web-client").string();
  const char* three = three_dir.c_str();
  if (!std::filesystem::exists(std::filesystem::path(three_dir) / "node_modules/three") ||
      std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no node_modules/three in " << three_dir
                 << " (set EMALIVE_THREE_DIR, or run web-client/scripts/build.sh) or no node";
  TempDir dir;
  auto want = writeBvh((dir / "s.bvh").string(), true, 30);
  const int frame = 17;
  std::string cmd = "node '" + (sourceDir() / "tests/protocol/threejs_bvh_check.mjs").string() + "' '" + three +
                    "' '" + (dir / "s.bvh").string() + "' " + std::to_string(frame) + " > '" +
                    (dir / "out.txt").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readBytes(dir / "out.txt");
  std::istringstream out(readBytes(dir / "out.txt"));
  std::vector<std::string> names = {"TT", "TB", "UL", "LL"};
  for (int c = 0; c < 4; ++c) {
    std::string name;
    double v[6];
    ASSERT_TRUE(out >> name >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]) << readBytes(dir / "out.txt");
    EXPECT_EQ(name, names[c]);
    const PosRecord& w = want[4 * frame + c];
    EXPECT_NEAR(v[0], w.x_mm, 1e-4);
    EXPECT_NEAR(v[1], w.y_mm, 1e-4);
    EXPECT_NEAR(v[2], w.z_mm, 1e-4);
    Vec a = axisOf(w.phi_deg, w.theta_deg);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[3 + k], a[k], 1e-5) << name;
  }
}

}  // namespace
}  // namespace emalive::test

namespace emalive::test {
namespace {

// Optional cross-check with Blender's BVH importer; runs when `blender` is on the PATH.
TEST(Bvh, BlenderImportsBothVariantsWithTheSamePositionsAndAxes) {
  if (std::system("blender --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "blender not installed";
  TempDir dir;
  for (bool single : {false, true}) {
    auto want = writeBvh((dir / "b.bvh").string(), single, 30);
    const int frame = 11;
    std::string cmd = "blender -b --factory-startup --python '" +
                      (sourceDir() / "tests/protocol/blender_bvh_check.py").string() + "' -- '" +
                      (dir / "b.bvh").string() + "' " + std::to_string(frame) + " > '" + (dir / "out.txt").string() +
                      "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << readBytes(dir / "out.txt");
    std::istringstream out(readBytes(dir / "out.txt"));
    std::map<std::string, std::array<double, 6>> bones;
    for (std::string line; std::getline(out, line);) {
      std::istringstream l(line);
      std::string tag, name;
      std::array<double, 6> v;
      if (l >> tag >> name >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] && tag == "BONE") bones[name] = v;
    }
    std::vector<std::string> names = {"TT", "TB", "UL", "LL"};
    for (int c = 0; c < 4; ++c) {
      ASSERT_TRUE(bones.count(names[c])) << readBytes(dir / "out.txt");
      const auto& v = bones[names[c]];
      const PosRecord& w = want[4 * frame + c];
      EXPECT_NEAR(v[0], w.x_mm, 1e-4);
      EXPECT_NEAR(v[1], w.y_mm, 1e-4);
      EXPECT_NEAR(v[2], w.z_mm, 1e-4);
      Vec a = axisOf(w.phi_deg, w.theta_deg);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[3 + k], a[k], 1e-5) << names[c] << (single ? " single" : " multi");
    }
  }
}

}  // namespace
}  // namespace emalive::test
