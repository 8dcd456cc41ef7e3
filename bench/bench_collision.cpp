// The tongue collision pass alone (TongueCollider::apply on skinned positions and normals)
// against the demo maxilla and mandible, for the demo tongue (~3 k vertices) and a ~10 k-vertex
// tongue, without contact (tongue lowered clear of the palate and upper teeth, maxilla only:
// only the per-vertex rejection runs) and with contact (coils raised 10 mm into the palate:
// push, propagation, normals). Also the whole Rig::evaluate with and without collision. Each
// iteration restores the skinned frame first; `restore_only` measures that copy alone.
// Run: build/bench/bench_collision [--benchmark_filter=...]
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/rig.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>

using namespace emalive::core::rig;

namespace {

struct Scene {
  assets::DemoAssets a = assets::makeDemoAssets();
  std::unique_ptr<Rig> free_rig, rig;
  RigFrame skinned;  // the frame before collision
  TongueCollider collider;
  Eigen::Matrix3Xd coils;

  Scene(bool large, double raise_mm, bool mandible = true) {
    const TriMesh tongue = large ? assets::demoTongue(a.rig, 96, 91) : a.tongue;
    free_rig = std::make_unique<Rig>(a.rig, tongue);
    RigDescription d = a.rig;
    d.collision.enabled = true;
    d.collision.mandible = mandible;
    rig = std::make_unique<Rig>(d, tongue, a.maxilla, a.mandible);
    collider = *rig->collider();
    coils = rig->bindPose();
    for (int s = 0; s < 3; ++s) coils(2, s) += raise_mm;
    skinned = free_rig->makeFrame();
    free_rig->evaluate(coils, skinned);
  }
};

// Raised into the palate (both meshes; as far as tests/rig/collision_test.cpp raises the demo
// tongue, which at rest lies within the dental arches) / lowered 7 mm against the maxilla only,
// so that "no contact" cannot touch the lower teeth; every vertex is still inside the maxilla's
// grid.
constexpr double kContactMm = 10.0, kClearMm = -7.0;

void collisionPass(benchmark::State& state, bool large, double raise_mm) {
  Scene sc(large, raise_mm, raise_mm > 0);
  Eigen::Matrix3Xf pos = sc.skinned.tongue_pos_mm, nrm = sc.skinned.tongue_normals;
  CollisionStats s;
  for (auto _ : state) {
    pos = sc.skinned.tongue_pos_mm;
    nrm = sc.skinned.tongue_normals;
    s = sc.collider.apply(sc.skinned.T_head_mandible, pos, nrm);
    benchmark::DoNotOptimize(pos.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = static_cast<double>(pos.cols());
  state.counters["pushed"] = s.pushed_vertices;
  state.counters["moved"] = s.moved_vertices;
  state.counters["max_pen_mm"] = s.max_penetration_mm;
}

void restoreOnly(benchmark::State& state, bool large) {
  Scene sc(large, 0.0);
  Eigen::Matrix3Xf pos = sc.skinned.tongue_pos_mm, nrm = sc.skinned.tongue_normals;
  for (auto _ : state) {
    pos = sc.skinned.tongue_pos_mm;
    nrm = sc.skinned.tongue_normals;
    benchmark::DoNotOptimize(pos.data());
    benchmark::ClobberMemory();
  }
}

void rigEvaluate(benchmark::State& state, bool large, bool collide, double raise_mm) {
  Scene sc(large, raise_mm);
  Rig& rig = collide ? *sc.rig : *sc.free_rig;
  RigFrame f = rig.makeFrame();
  for (auto _ : state) {
    rig.evaluate(sc.coils, f);
    benchmark::DoNotOptimize(f.tongue_pos_mm.data());
    benchmark::ClobberMemory();
  }
  state.counters["pushed"] = f.collision_pushed_vertices;
}

}  // namespace

BENCHMARK_CAPTURE(collisionPass, demo_tongue_no_contact, false, kClearMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(collisionPass, demo_tongue_contact, false, kContactMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(collisionPass, tongue_10k_no_contact, true, kClearMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(collisionPass, tongue_10k_contact, true, kContactMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(restoreOnly, demo_tongue, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(restoreOnly, tongue_10k, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, demo_tongue_without_collision, false, false, kContactMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, demo_tongue_with_collision, false, true, kContactMm)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, tongue_10k_with_collision, true, true, kContactMm)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
