// Rig evaluation per frame (hooks → NURBS → spline IK → skinning, positions and normals) for the
// demo tongue (~3 k vertices) and a ~10 k-vertex tongue, skinning alone (clustered SoA LBS vs the
// naive per-vertex gather, and DQS), and the curve + IK part alone; the whole rig with coil pins. Before the Google Benchmark
// runs, prints the naive / clustered LBS time ratio measured side by side (thread CPU time).
// Run: build/bench/bench_rig [--benchmark_filter=...]
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/skinning.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <ctime>

using namespace emalive::core::rig;

namespace {

TriMesh tongueMesh(bool large) {
  const RigDescription d = assets::demoRigDescription();
  return large ? assets::demoTongue(d, 96, 91) : assets::demoTongue(d);
}

// Coil positions moving as in speech: a few mm at a few Hz.
void moveCoils(const Eigen::Matrix3Xd& bind, int frame, Eigen::Matrix3Xd& out) {
  const double t = frame / 200.0;
  out = bind;
  for (int s = 0; s < 3; ++s)
    out.col(s) += Eigen::Vector3d(3.0 * std::sin(9.0 * t + s), 0.5 * std::sin(5.0 * t),
                                  5.0 * std::sin(13.0 * t + 0.7 * s));
  out(2, 3) -= 4.0 * (1.0 - std::cos(6.0 * t));
}

void rigEvaluate(benchmark::State& state, bool large, SkinningMethod method, bool pins = false) {
  RigDescription d = assets::demoRigDescription();
  d.skinning = method;
  d.pins.enabled = pins;
  Rig rig(d, tongueMesh(large));
  RigFrame f = rig.makeFrame();
  Eigen::Matrix3Xd c = rig.bindPose();
  int frame = 0;
  for (auto _ : state) {
    moveCoils(rig.bindPose(), frame++, c);
    rig.evaluate(c, f);
    benchmark::DoNotOptimize(f.tongue_pos_mm.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = rig.tongueRest().vertexCount();
  if (rig.pins()) state.counters["pinned_vertices"] = rig.pins()->touchedVertexCount();
}

struct SkinFixture {
  TriMesh mesh;
  SkinWeights weights;
  std::vector<SkinMatrix> matrices;
  std::vector<BonePose> rest, pose;
  explicit SkinFixture(bool large) : mesh(tongueMesh(large)) {
    Rig rig(assets::demoRigDescription(), mesh);
    mesh = rig.tongueRest();
    weights = rig.weights();
    RigFrame f = rig.makeFrame();
    Eigen::Matrix3Xd c;
    moveCoils(rig.bindPose(), 37, c);
    rig.evaluate(c, f);
    rest = rig.chain().rest();
    pose = f.bones;
    for (std::size_t b = 0; b < rest.size(); ++b)
      matrices.push_back(toSkinMatrix(skinTransform(rest[b], pose[b])));
  }
};

void skinClustered(benchmark::State& state, bool large) {
  SkinFixture fx(large);
  LinearBlendSkinner lbs(fx.mesh.positions_mm, fx.mesh.normals, fx.weights,
                         static_cast<int>(fx.rest.size()));
  Eigen::Matrix3Xf p = fx.mesh.positions_mm, n = fx.mesh.normals;
  for (auto _ : state) {
    lbs.skin(fx.matrices.data(), p, n);
    benchmark::DoNotOptimize(p.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = fx.mesh.vertexCount();
  state.counters["clusters"] = lbs.clusterCount();
}

void skinNaive(benchmark::State& state, bool large) {
  SkinFixture fx(large);
  Eigen::Matrix3Xf p = fx.mesh.positions_mm, n = fx.mesh.normals;
  for (auto _ : state) {
    skinLinearNaive(fx.mesh.positions_mm, fx.mesh.normals, fx.weights, fx.matrices.data(), p, n);
    benchmark::DoNotOptimize(p.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = fx.mesh.vertexCount();
}

void skinDq(benchmark::State& state, bool large) {
  SkinFixture fx(large);
  DualQuaternionSkinner dqs(fx.mesh.positions_mm, fx.mesh.normals, fx.weights,
                            static_cast<int>(fx.rest.size()));
  Eigen::Matrix3Xf p = fx.mesh.positions_mm, n = fx.mesh.normals;
  for (auto _ : state) {
    dqs.skin(fx.rest.data(), fx.pose.data(), p, n);
    benchmark::DoNotOptimize(p.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = fx.mesh.vertexCount();
}

void curveAndIk(benchmark::State& state) {
  const RigDescription d = assets::demoRigDescription();
  Eigen::Matrix3Xd p(3, d.curve.points_mm.size());
  for (std::size_t i = 0; i < d.curve.points_mm.size(); ++i) p.col(i) = d.curve.points_mm[i];
  NurbsCurve curve(d.curve.order, p, Eigen::VectorXd::Ones(p.cols()));
  ArcLengthPolyline pl;
  pl.reserve(curve.pointCount(), d.curve.resolution);
  pl.rebuild(curve);
  SplineIkChain chain(evenJointsOnCurve(pl, d.chain.bone_count), Eigen::Vector3d::UnitY(), d.chain);
  std::vector<BonePose> out(chain.boneCount());
  int frame = 0;
  for (auto _ : state) {
    curve.setPosition(4, p.col(4) + Eigen::Vector3d(0, 0, std::sin(0.01 * frame++)));
    pl.rebuild(curve);
    chain.solve(pl, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

// Side-by-side wall time of the two LBS variants on the same data, printed as a ratio.
void printRatio(bool large) {
  SkinFixture fx(large);
  LinearBlendSkinner lbs(fx.mesh.positions_mm, fx.mesh.normals, fx.weights,
                         static_cast<int>(fx.rest.size()));
  Eigen::Matrix3Xf p = fx.mesh.positions_mm, n = fx.mesh.normals;
  // Best of 7 runs of 200 calls, in this thread's CPU time (robust to other load on the machine).
  auto cpuMicros = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
  };
  auto time = [&](auto&& f) {
    double best = 1e30;
    for (int rep = 0; rep < 7; ++rep) {
      const double t0 = cpuMicros();
      for (int i = 0; i < 200; ++i) f();
      best = std::min(best, (cpuMicros() - t0) / 200);
    }
    return best;
  };
  const double clustered = time([&] { lbs.skin(fx.matrices.data(), p, n); });
  const double naive = time([&] {
    skinLinearNaive(fx.mesh.positions_mm, fx.mesh.normals, fx.weights, fx.matrices.data(), p, n);
  });
  std::printf("LBS %d vertices (positions + normals), best thread CPU time per call: clustered SoA "
              "%.1f us, naive gather %.1f us, naive/clustered = %.2fx\n",
              fx.mesh.vertexCount(), clustered, naive, naive / clustered);
}

}  // namespace

BENCHMARK_CAPTURE(rigEvaluate, demo_tongue_lbs, false, SkinningMethod::Linear)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, tongue_10k_lbs, true, SkinningMethod::Linear)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, tongue_10k_dqs, true, SkinningMethod::DualQuaternion)->Unit(benchmark::kMicrosecond);
// With coil pins (radius 20 mm, T1..T3): the whole rig, the pins' share is the difference.
BENCHMARK_CAPTURE(rigEvaluate, demo_tongue_lbs_pins, false, SkinningMethod::Linear, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(rigEvaluate, tongue_10k_lbs_pins, true, SkinningMethod::Linear, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(skinClustered, demo_tongue, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(skinClustered, tongue_10k, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(skinNaive, demo_tongue, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(skinNaive, tongue_10k, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(skinDq, tongue_10k, true)->Unit(benchmark::kMicrosecond);
BENCHMARK(curveAndIk)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  printRatio(false);
  printRatio(true);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
