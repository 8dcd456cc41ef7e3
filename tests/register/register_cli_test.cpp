// `emalive register` end to end: the demo maxilla and mandible moved into a "scan frame" by a
// known rigid transform, registered back onto the demo palate's midline (a palate JSON) or onto
// the tongue envelope of a simulated mngu0 session; the rig file written must load as a Rig.
// Bad input: missing files, a contour with too few points, a mesh without a palate region,
// a broken mesh file, a bad option.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "protocol/mesh/mesh_file.hpp"
#include "server/core/register/decimate.hpp"
#include "server/core/register/surface_index.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/solve/palate_json.hpp"
#include "tests/register/register_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

namespace fs = std::filesystem;
using Eigen::Isometry3d;
using Eigen::Vector3d;

void writePalate(const fs::path& path, const std::vector<Vector3d>& points) {
  core::PalateFile f;
  f.contour.points_mm = points;
  f.head_frame = "reference_rule";
  f.source = "demo maxilla midline";
  f.sensor = 1;
  std::ofstream(path) << core::palateToJson(f);
}

// Largest distance of a's vertices from b's surface (import welds duplicate vertices, which
// renumbers them, so vertex-by-vertex comparison does not apply).
double maxDistance(const core::rig::TriMesh& a, const core::rig::TriMesh& b) {
  const core::registration::SurfaceIndex surface(b.positions_mm.cast<double>(), b.triangles);
  double worst = 0;
  for (int v = 0; v < a.vertexCount(); ++v)
    worst = std::max(worst, surface.closest(a.positions_mm.col(v).cast<double>()).distance_mm);
  return worst;
}

class RegisterCli : public ::testing::Test {
 protected:
  void SetUp() override {
    assets_ = core::rig::assets::makeDemoAssets();
    scan_.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Vector3d(0.3, 0.5, 0.8).normalized()).toRotationMatrix();
    scan_.translation() = Vector3d(8.0, -6.0, 5.0);
    namespace rio = core::rig::io;
    protocol::writeMeshFile(dir_ / "maxilla.ply", rio::toMesh(testing_register::transformed(assets_.maxilla, scan_)));
    protocol::writeMeshFile(dir_ / "mandible.obj", rio::toMesh(testing_register::transformed(assets_.mandible, scan_)));
    writePalate(dir_ / "palate.json", testing_register::demoPalateMidline(assets_.maxilla));
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  TempDir dir_;
  core::rig::assets::DemoAssets assets_;
  Isometry3d scan_ = Isometry3d::Identity();
};

TEST_F(RegisterCli, ContourPutsTheScansBackAndWritesALoadableRig) {
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("maxilla.ply"),
                                 "--mandible", path("mandible.obj"), "-o", path("out/rig.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  std::cout << r.err;
  EXPECT_NE(r.err.find("palate fit: rms"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("inlier"), std::string::npos) << r.err;
  for (const char* f : {"out/rig.json", "out/rig-maxilla.ply", "out/rig-mandible.ply", "out/rig-tongue.ply"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  // Loads as the server loads a rig; the registered maxilla and mandible are back on the demo ones
  // (the contour lies exactly on the demo palate: the residual is the mesh-to-float round trip).
  const core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(dir_ / "out/rig.json");
  EXPECT_NO_THROW((void)core::rig::io::makeRig(loaded, "rig.json"));
  EXPECT_LT(maxDistance(loaded.maxilla, assets_.maxilla), 0.5);
  EXPECT_LT(maxDistance(loaded.mandible, assets_.mandible), 0.5);
  EXPECT_LT(maxDistance(loaded.tongue, assets_.tongue), 1e-3);
}

TEST_F(RegisterCli, TongueGivenInTheScanFrameFollowsTheMaxilla) {
  protocol::writeMeshFile(dir_ / "tongue.obj",
                          core::rig::io::toMesh(testing_register::transformed(assets_.tongue, scan_)));
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("maxilla.ply"),
                                 "--tongue", path("tongue.obj"), "-o", path("t/rig.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  const core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(dir_ / "t/rig.json");
  EXPECT_LT(maxDistance(loaded.tongue, assets_.tongue), 0.5);
  EXPECT_TRUE(loaded.file.mandible_mesh.empty());
}

TEST_F(RegisterCli, SessionTongueEnvelopeGivesTheContour) {
  // A simulated mngu0 palate-trace session: T1 drawn along the simulator's palate, which is not the
  // demo maxilla's palate (docs/simulator.md): the fit must still converge with a reported residual,
  // and the right way round (its best fit by residual alone is back to front: docs/register.md).
  const CliResult sim = runEmalive(dir_, {"simulate", path("sess"), "--seconds", "12", "--seed", "3", "--kind", "palate"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("sess/0001.truth.pos"), "--maxilla",
                                 (sourceDir() / "config/assets/maxilla.ply").string(), "--max-rms-mm", "2", "-o", path("s/rig.json")});
  std::cout << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("upper envelope of"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the right way round"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "s/rig.json"));
  const core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(dir_ / "s/rig.json");
  ASSERT_EQ(loaded.maxilla.triangleCount(), assets_.maxilla.triangleCount());

  // Where the maxilla lands. config/assets/maxilla.ply is the demo maxilla already in the head
  // frame, so the registration should be near the identity. The written maxilla is the input as the
  // command prepares it (welded; no decimation below 20 000 vertices), moved rigidly: vertex i of
  // one is vertex i of the other, and the Umeyama fit between them is the registration itself.
  const core::rig::TriMesh input = core::registration::decimateMesh(core::rig::io::toTriMesh(
      protocol::readMeshFile((sourceDir() / "config/assets/maxilla.ply").string()))).mesh;
  ASSERT_EQ(loaded.maxilla.vertexCount(), input.vertexCount());
  const Eigen::Matrix3Xd src = input.positions_mm.cast<double>(), dst = loaded.maxilla.positions_mm.cast<double>();
  Isometry3d T(Eigen::umeyama(src, dst, false));
  EXPECT_LT(((T * src) - dst).colwise().norm().maxCoeff(), 0.01);  // a rigid move (float round trip)
  // The upper incisor tip: the head frame's origin (docs/head-frame.md); the demo maxilla's central
  // incisal edges are at z = 0, 1-2 mm behind it.
  const Vector3d tip = T * Vector3d::Zero();
  const double rotation_deg = testing_register::rotationDeg(T);
  std::cout << "session fit: rotation " << rotation_deg << " deg from the demo pose; incisor tip (0, 0, 0) -> ("
            << tip.transpose() << ") mm\n";
  // The simulator's palate (docs/simulator.md: up 13 mm from 4 to 35 mm behind the incisor coil,
  // down 4 mm to 52 mm) is not the demo maxilla's vault (up 7.5 mm from 4 to 28 mm behind the
  // origin, then level to 46 mm), so the fit is only as good as the shapes agree: measured 7.8 deg
  // (pitch) and the tip 4.2 mm back. The bounds are about twice that, far
  // from the back-to-front fit that wins on residual alone (rms 0.54 mm against 0.60 mm; measured
  // with PalateRegistrationOptions::rank_by_arch off: 180 deg, tip at (-52, 0.2, 9.4) mm).
  EXPECT_LT(rotation_deg, 20.0);
  EXPECT_LT(std::abs(tip.x()), 8.0);
  EXPECT_LT(tip.norm(), 10.0);
}

TEST_F(RegisterCli, MissingFilesAreUsageErrors) {
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("nope.ply")});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("nope.ply"), std::string::npos) << r.err;
  const CliResult r2 = runEmalive(dir_, {"register", "--maxilla", path("maxilla.ply")});
  EXPECT_EQ(r2.code, 2) << r2.err;
  EXPECT_NE(r2.err.find("--palate"), std::string::npos) << r2.err;
}

TEST_F(RegisterCli, ContourWithTooFewPointsIsADataError) {
  std::vector<Vector3d> few = testing_register::demoPalateMidline(assets_.maxilla);
  few.resize(4);
  writePalate(dir_ / "few.json", few);
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("few.json"), "--maxilla", path("maxilla.ply"),
                                 "-o", path("x/rig.json")});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("4 points, at least 8"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x/rig.json"));
}

TEST_F(RegisterCli, MeshWithoutPalateRegionIsADataError) {
  // Two separate blocks either side of the midline: nothing for the contour to lie on.
  std::ofstream(dir_ / "blocks.obj") << "v 0 -30 0\nv 10 -30 0\nv 10 -20 0\nv 0 -20 0\n"
                                        "v 0 -30 10\nv 10 -30 10\nv 10 -20 10\nv 0 -20 10\n"
                                        "v 0 20 0\nv 10 20 0\nv 10 30 0\nv 0 30 0\n"
                                        "v 0 20 10\nv 10 20 10\nv 10 30 10\nv 0 30 10\n"
                                        "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
                                        "f 9 12 11 10\nf 13 14 15 16\nf 9 10 14 13\nf 10 11 15 14\nf 11 12 16 15\n"
                                        "f 12 9 13 16\n";
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("blocks.obj"),
                                 "-o", path("x/rig.json")});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("blocks.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("palate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("symmetry"), std::string::npos) << r.err;
}

TEST_F(RegisterCli, BrokenMeshAndBadOptions) {
  std::ofstream(dir_ / "broken.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
  const CliResult r = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("broken.ply")});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("broken.ply"), std::string::npos) << r.err;
  const CliResult loss = runEmalive(dir_, {"register", "--palate", path("palate.json"), "--maxilla", path("maxilla.ply"),
                                    "--loss", "gauss"});
  EXPECT_EQ(loss.code, 2) << loss.err;
  EXPECT_NE(loss.err.find("tukey"), std::string::npos) << loss.err;
  std::ofstream(dir_ / "bad.json") << "{\"format\": \"emalive-palate\"";
  const CliResult json = runEmalive(dir_, {"register", "--palate", path("bad.json"), "--maxilla", path("maxilla.ply")});
  EXPECT_EQ(json.code, 1) << json.err;
  EXPECT_NE(json.err.find("bad.json"), std::string::npos) << json.err;
}

}  // namespace
}  // namespace emalive::test
