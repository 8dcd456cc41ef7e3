// Decimation of big scans (meshoptimizer): the demo maxilla subdivided to 10^5..10^6 vertices
// goes back down to the target count, keeps its shape and stays closed where it was closed.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "server/core/register/decimate.hpp"
#include "server/core/register/surface_index.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "tests/register/register_test_support.hpp"

namespace emalive::core::registration {
namespace {

using testing_register::subdivide;

// Edges used by exactly one triangle (the mesh's open border).
int borderEdges(const rig::TriMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (int t = 0; t < m.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) ++count[std::minmax(m.triangles(k, t), m.triangles((k + 1) % 3, t))];
  int n = 0;
  for (const auto& [e, c] : count) n += c == 1;
  return n;
}

// Largest distance from the decimated vertices to the original surface.
double maxDeviation(const rig::TriMesh& original, const rig::TriMesh& decimated) {
  const SurfaceIndex surface(original.positions_mm.cast<double>(), original.triangles);
  double worst = 0;
  for (int v = 0; v < decimated.vertexCount(); ++v)
    worst = std::max(worst, surface.closest(decimated.positions_mm.col(v).cast<double>()).distance_mm);
  return worst;
}

TEST(Decimate, BigMaxillaReachesTheTargetCount) {
  const rig::TriMesh demo = rig::assets::demoMaxilla();
  const rig::TriMesh big = subdivide(subdivide(subdivide(demo)));  // ~64x triangles
  ASSERT_GE(big.vertexCount(), 100000);
  ASSERT_LE(big.vertexCount(), 1000000);
  DecimateOptions o;
  o.target_vertices = 20000;
  const DecimateResult d = decimateMesh(big, o);
  std::cout << big.vertexCount() << " vertices -> " << d.mesh.vertexCount() << " in " << d.passes
            << " passes, error " << d.error_mm << " mm\n";
  EXPECT_TRUE(d.decimated);
  EXPECT_EQ(d.input_vertices, big.vertexCount());
  EXPECT_NEAR(d.mesh.vertexCount(), o.target_vertices, o.tolerance * o.target_vertices);
  EXPECT_TRUE(rig::checkMesh(d.mesh, "decimated").empty());
  EXPECT_EQ(d.mesh.normals.cols(), d.mesh.vertexCount());
  // Subdivision adds no shape: the decimated mesh stays on the demo surface.
  EXPECT_LT(maxDeviation(demo, d.mesh), 0.1);
}

TEST(Decimate, WeldsDuplicatesAndKeepsClosedMeshesClosed) {
  // The demo tongue is watertight; a scan-like copy repeats every vertex per triangle.
  const rig::TriMesh tongue = subdivide(subdivide(rig::assets::demoTongue(rig::assets::demoRigDescription())));
  ASSERT_EQ(borderEdges(tongue), 0);
  rig::TriMesh soup;
  soup.positions_mm.resize(3, 3 * tongue.triangleCount());
  soup.triangles.resize(3, tongue.triangleCount());
  for (int t = 0; t < tongue.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      soup.positions_mm.col(3 * t + k) = tongue.positions_mm.col(tongue.triangles(k, t));
      soup.triangles(k, t) = 3 * t + k;
    }
  DecimateOptions o;
  o.target_vertices = 4000;
  const DecimateResult d = decimateMesh(soup, o);
  EXPECT_EQ(d.welded_vertices, tongue.vertexCount());
  EXPECT_NEAR(d.mesh.vertexCount(), o.target_vertices, o.tolerance * o.target_vertices);
  EXPECT_EQ(borderEdges(d.mesh), 0);
  EXPECT_LT(maxDeviation(tongue, d.mesh), 0.5);
}

TEST(Decimate, SmallMeshesAreOnlyWelded) {
  const rig::TriMesh demo = rig::assets::demoMaxilla();
  DecimateOptions o;
  o.target_vertices = 20000;
  const DecimateResult d = decimateMesh(demo, o);
  EXPECT_FALSE(d.decimated);
  EXPECT_LE(d.mesh.vertexCount(), demo.vertexCount());
  EXPECT_EQ(d.mesh.triangleCount(), demo.triangleCount());
}

}  // namespace
}  // namespace emalive::core::registration
