// The targets stage's cost per frame (docs/biofeedback.md): it runs at the device rate, so
// 20 active targets must cost a small part of a 5 ms frame (200 Hz) or 0.8 ms (1250 Hz AG501).
//   scorer_20_spheres   core scoring only (distances, scores, dwell and events)
//   stage_20_spheres    the daemon's stage: scoring plus the per-frame `targets` JSON message
//   stage_contour       one contour target on the demo tongue's midsagittal section (the rig mesh)
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include "protocol/frame.hpp"
#include "protocol/math_constants.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/targets/target_scorer.hpp"
#include "server/core/targets/target_set_json.hpp"
#include "server/daemon/stages/targets_stage.hpp"

using namespace emalive;

namespace {

// 20 spheres on the tongue coils (T1, T2, T3 by turns), centres on a ring the coils cross.
std::string twentySpheres() {
  std::string s = R"({"targets":[)";
  const char* sensors[] = {"T1", "T2", "T3"};
  for (int i = 0; i < 20; ++i) {
    const double a = 2 * kPi * i / 20;
    s += std::string(i ? "," : "") + R"({"name":"t)" + std::to_string(i) + R"(","sensor":")" + sensors[i % 3] +
         R"(","center_mm":[)" + std::to_string(40 + 5 * std::cos(a)) + ",0," + std::to_string(5 * std::sin(a)) +
         R"(],"radius_mm":2,"outer_mm":6,"dwell_ms":100})";
  }
  return s + "]}";
}

// Coil motion: a circle of radius 5 mm at 1 Hz through the ring.
Eigen::Vector3d coil(int k, double rate) {
  const double t = k / rate;
  return {40 + 5 * std::cos(2 * kPi * t), 0, 5 * std::sin(2 * kPi * t)};
}

void scorer20(benchmark::State& state) {
  core::TargetScorer scorer(core::targetSetFromJson(twentySpheres(), "bench"));
  std::vector<Eigen::Vector3d> pos(20);
  std::vector<core::TargetReading> readings;
  std::vector<core::TargetEvent> events;
  int k = 0;
  for (auto _ : state) {
    for (auto& p : pos) p = coil(k, 200.0);
    core::TargetFrameInput in;
    in.seq = static_cast<std::uint64_t>(k);
    in.t_device_s = k / 200.0;
    in.sensor_mm = &pos;
    events.clear();
    scorer.update(in, readings, events);
    benchmark::DoNotOptimize(readings.data());
    ++k;
  }
}
BENCHMARK(scorer20)->Name("scorer_20_spheres")->Unit(benchmark::kMicrosecond);

void stage20(benchmark::State& state) {
  const core::SensorLayout layout = *core::builtinLayout("mngu0");
  server::TargetsStage stage(layout, nullptr);
  stage.setTargets(core::targetSetFromJson(twentySpheres(), "bench"));
  protocol::Frame input;
  server::PipelineFrame frame;
  frame.input = &input;
  frame.poses.resize(static_cast<std::size_t>(layout.channelCount()));
  int k = 0;
  for (auto _ : state) {
    input.seq = static_cast<std::uint64_t>(k);
    input.t_device_s = k / 200.0;
    for (auto& p : frame.poses) {
      p.pos_mm = coil(k, 200.0);
      p.status = protocol::CoilStatus::Ok;
    }
    frame.targets_message.clear();
    frame.target_events.clear();
    stage.process(frame);
    benchmark::DoNotOptimize(frame.targets_message.data());
    ++k;
  }
  state.counters["message_bytes"] = double(frame.targets_message.size());
}
BENCHMARK(stage20)->Name("stage_20_spheres")->Unit(benchmark::kMicrosecond);

void stageContour(benchmark::State& state) {
  const core::SensorLayout layout = *core::builtinLayout("mngu0");
  const core::rig::assets::DemoAssets assets = core::rig::assets::makeDemoAssets();
  const core::rig::TriMesh& tongue = assets.tongue;
  server::TargetsStage stage(layout, &tongue.triangles);
  stage.setTargets(core::targetSetFromJson(
      R"({"targets":[{"name":"c","shape":"contour","points_mm":[[60,10],[45,14],[30,16],[15,14],[0,10]],"radius_mm":1.5}]})",
      "bench"));
  protocol::Frame input;
  server::PipelineFrame frame;
  frame.input = &input;
  frame.poses.resize(static_cast<std::size_t>(layout.channelCount()));
  auto mesh = std::make_shared<protocol::MeshFrame>();
  mesh->tongue_xyz.assign(tongue.positions_mm.data(), tongue.positions_mm.data() + tongue.positions_mm.size());
  frame.mesh = mesh;
  int k = 0;
  for (auto _ : state) {
    input.seq = static_cast<std::uint64_t>(k++);
    frame.targets_message.clear();
    stage.process(frame);
    benchmark::DoNotOptimize(frame.targets_message.data());
  }
  state.counters["tongue_triangles"] = double(tongue.triangles.cols());
}
BENCHMARK(stageContour)->Name("stage_contour")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
