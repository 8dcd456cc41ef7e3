#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/rig/rig.hpp"
#include "tests/test_support.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <map>

using namespace emalive::core::rig;

namespace {
const assets::DemoAssets& demo() {
  static const assets::DemoAssets a = assets::makeDemoAssets();
  return a;
}
double signedVolume(const TriMesh& m) {
  double v = 0.0;
  for (int t = 0; t < m.triangleCount(); ++t) {
    const Eigen::Vector3d a = m.positions_mm.col(m.triangles(0, t)).cast<double>();
    const Eigen::Vector3d b = m.positions_mm.col(m.triangles(1, t)).cast<double>();
    const Eigen::Vector3d c = m.positions_mm.col(m.triangles(2, t)).cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}
}  // namespace

TEST(DemoAssets, TongueIsAWatertightOutwardMeshOfAFewThousandVertices) {
  const TriMesh& t = demo().tongue;
  EXPECT_GE(t.vertexCount(), 2000);
  EXPECT_LE(t.vertexCount(), 8000);
  EXPECT_EQ(checkMesh(t, "tongue"), "");
  // Every directed edge appears once and its reverse once: closed, consistently oriented.
  std::map<std::pair<int, int>, int> edges;
  for (int i = 0; i < t.triangleCount(); ++i)
    for (int k = 0; k < 3; ++k) ++edges[{t.triangles(k, i), t.triangles((k + 1) % 3, i)}];
  for (const auto& [e, n] : edges) {
    ASSERT_EQ(n, 1) << e.first << "-" << e.second;
    ASSERT_EQ(edges.count({e.second, e.first}), 1u) << e.first << "-" << e.second;
  }
  // Euler characteristic of a sphere.
  EXPECT_EQ(t.vertexCount() - static_cast<int>(edges.size()) / 2 + t.triangleCount(), 2);
  // Volume of an adult tongue is in the order of 60–100 cm³; positive = normals outward.
  EXPECT_GT(signedVolume(t), 40e3);
  EXPECT_LT(signedVolume(t), 140e3);
}

TEST(DemoAssets, AnatomyLiesWhereTheHeadFrameSaysItDoes) {
  const TriMesh& t = demo().tongue;
  const Eigen::Vector3f lo = t.positions_mm.rowwise().minCoeff(), hi = t.positions_mm.rowwise().maxCoeff();
  EXPECT_GT(hi.x(), -14.0f);  // tip ~10 mm behind the incisors
  EXPECT_LT(hi.x(), -7.0f);   // clear of the lower incisors
  EXPECT_LT(lo.x(), -55.0f);  // root 60–70 mm back
  EXPECT_NEAR(hi.y(), -lo.y(), 0.01f);  // symmetric
  const TriMesh& mx = demo().maxilla;
  EXPECT_NEAR(mx.positions_mm.row(2).minCoeff(), 0.0f, 2.5f);  // occlusal plane at z ~ 0
  EXPECT_GT(mx.positions_mm.row(2).maxCoeff(), 15.0f);          // palate vault 15–20 mm up
  EXPECT_LT(mx.positions_mm.row(2).maxCoeff(), 22.0f);
  EXPECT_NEAR(mx.positions_mm.row(0).maxCoeff(), 0.0f, 3.0f);   // incisors at the origin
  const TriMesh& md = demo().mandible;
  EXPECT_LT(md.positions_mm.row(2).minCoeff(), -25.0f);
  EXPECT_GT(signedVolume(md), 0.0);
}

TEST(DemoAssets, CoilsSitOnTheDorsumAtTheirDistancesBehindTheTip) {
  std::map<std::string, Eigen::Vector3d> bind(demo().rig.bind_pose_mm.begin(),
                                              demo().rig.bind_pose_mm.end());
  const TriMesh& t = demo().tongue;
  const double tip_x = t.positions_mm.row(0).maxCoeff();
  for (const char* s : {"T1", "T2", "T3"}) {
    double nearest = 1e9;
    for (int v = 0; v < t.vertexCount(); ++v)
      nearest = std::min(nearest, (t.positions_mm.col(v).cast<double>() - bind[s]).norm());
    EXPECT_LT(nearest, 1.5) << s;
  }
  EXPECT_NEAR(tip_x - bind["T1"].x(), 12.0, 6.0);
  EXPECT_NEAR(tip_x - bind["T2"].x(), 27.0, 6.0);
  EXPECT_NEAR(tip_x - bind["T3"].x(), 45.0, 8.0);
}

TEST(DemoAssets, CommittedConfigFilesMatchTheGenerator) {
  const auto rig_path = emalive::test::sourceDir() / "config/rigs/mngu0.json";
  if (!std::filesystem::exists(rig_path)) GTEST_SKIP() << rig_path << " not generated yet";
  const io::LoadedRig loaded = io::loadRigFile(rig_path);
  const TriMesh* generated[] = {&demo().tongue, &demo().maxilla, &demo().mandible};
  const TriMesh* read[] = {&loaded.tongue, &loaded.maxilla, &loaded.mandible};
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(read[i]->vertexCount(), generated[i]->vertexCount())
        << "config/assets are stale: rerun emalive_make_assets";
    EXPECT_EQ(read[i]->triangles, generated[i]->triangles);
    EXPECT_LT((read[i]->positions_mm - generated[i]->positions_mm).cwiseAbs().maxCoeff(), 1e-3f)
        << "config/assets are stale: rerun emalive_make_assets";
  }
  // The default rig builds from the files (every tongue vertex enveloped).
  EXPECT_NO_THROW(io::makeRig(loaded, rig_path.string()));
}
