// `emalive register` costs: decimating a dental-cast-sized mesh (the demo maxilla subdivided to
// ~0.37 M and ~1.5 M vertices) to 20 k vertices with meshoptimizer, and registering the demo maxilla
// (moved by 10 deg / 11 mm) onto its palate midline (symmetry plane + 360 ICP starts + refinement).
// Run: build/bench/bench_register [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "server/core/register/decimate.hpp"
#include "server/core/register/palate_registration.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "tests/register/register_test_support.hpp"

namespace {

using namespace emalive::core;
namespace tr = emalive::testing_register;

void BM_Decimate(benchmark::State& state) {
  rig::TriMesh mesh = rig::assets::demoMaxilla();
  for (int i = 0; i < state.range(0); ++i) mesh = tr::subdivide(mesh);
  registration::DecimateOptions o;
  o.target_vertices = 20000;
  int kept = 0;
  for (auto _ : state) {
    const registration::DecimateResult d = registration::decimateMesh(mesh, o);
    kept = d.mesh.vertexCount();
    benchmark::DoNotOptimize(kept);
  }
  state.counters["input_vertices"] = mesh.vertexCount();
  state.counters["kept_vertices"] = kept;
}
BENCHMARK(BM_Decimate)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_RegisterDemoMaxilla(benchmark::State& state) {
  const rig::TriMesh maxilla = rig::assets::demoMaxilla();
  const std::vector<Eigen::Vector3d> contour = tr::demoPalateMidline(maxilla);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(8.0, -6.0, 5.0);
  const rig::TriMesh moved = tr::transformed(maxilla, T);
  const Eigen::Matrix3Xd v = moved.positions_mm.cast<double>();
  registration::PalateRegistration r;
  for (auto _ : state) {
    r = registration::registerPalate(v, moved.triangles, contour);
    benchmark::DoNotOptimize(r.fit.rms_mm);
  }
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  state.counters["vertices"] = maxilla.vertexCount();
  state.counters["rms_um"] = 1000.0 * r.fit.rms_mm;
}
BENCHMARK(BM_RegisterDemoMaxilla)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
