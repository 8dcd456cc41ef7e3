// `emalive solve`: the built binary end to end on generated .amp files (and the real demo trial):
// thread-count independence, status coding, calibration from --config, error exits.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/formats/pos_record.hpp"
#include "server/core/model/ag500_model.hpp"
#include "server/core/model/orientation.hpp"
#include "tests/core/solver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using core::Vec3;
using core::Vec6;

std::string readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::vector<protocol::PosRecord> readPos(const std::filesystem::path& p) {
  const std::string bytes = readBytes(p);
  std::vector<protocol::PosRecord> v(bytes.size() / sizeof(protocol::PosRecord));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(protocol::PosRecord));
  return v;
}

// Twelve simulated tracks (noise-free) written as an AG500 .amp; cf[c] scales channel c's
// amplitudes (its calibration). Returns the truth, sample-major.
std::vector<core::SensorPose> writeAmp(const std::filesystem::path& path, int samples,
                                       const std::vector<Vec6>& cf = std::vector<Vec6>(12, Vec6::Ones())) {
  const core::Ag500Model model;
  std::vector<core::SensorPose> truth(static_cast<std::size_t>(samples) * 12);
  std::vector<float> data(static_cast<std::size_t>(samples) * 72);
  for (int c = 0; c < 12; ++c) {
    const auto t = core::test::simulateTrack(model, 300 + c, samples, 200,
                                             Vec3(-40 + 16 * (c % 6), c < 6 ? -25 : 30, -30 + 10 * (c % 4)), 20, 0, cf[c]);
    for (int s = 0; s < samples; ++s) {
      truth[s * 12 + c] = t[s].truth;
      for (int k = 0; k < 6; ++k) data[s * 72 + 6 * c + k] = static_cast<float>(t[s].amplitudes[k]);
    }
  }
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * 4));
  return truth;
}

TEST(SolveCli, OutputIsIdenticalForAnyThreadCountAndMatchesTheTruth) {
  TempDir dir;
  const auto truth = writeAmp(dir / "in.amp", 600);
  std::string first;
  for (const char* threads : {"1", "3", "12"}) {
    const auto out = dir / (std::string("out") + threads + ".pos");
    const CliResult r = runEmalive(dir, {"solve", (dir / "in.amp").string(), out.string(), "--threads", threads});
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string bytes = readBytes(out);
    if (first.empty()) {
      first = bytes;
    } else {
      EXPECT_TRUE(bytes == first) << "--threads " << threads << " differs from --threads 1";
    }
  }
  const auto pos = readPos(dir / "out1.pos");
  ASSERT_EQ(pos.size(), truth.size());
  double worst = 0;
  int with_pose = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!std::isfinite(pos[i].x_mm)) continue;
    ++with_pose;
    EXPECT_GE(pos[i].extra, 1.0f) << "record " << i;  // converged, recovered or uncertain
    worst = std::max(worst, (Vec3(pos[i].x_mm, pos[i].y_mm, pos[i].z_mm) - truth[i].p_mm).norm());
    const Vec3 axis = core::axisFromAngles_deg(pos[i].phi_deg, pos[i].theta_deg);
    EXPECT_LT(core::angleBetween_deg(axis, truth[i].axis), 0.01) << "record " << i;
  }
  EXPECT_EQ(with_pose, static_cast<int>(pos.size()));
  EXPECT_LT(worst, 0.001);  // float32 storage of positions ~100 mm is ~1e-5 mm
}

TEST(SolveCli, NonFiniteAndDeadChannelsAreMarkedMissingWithNaNPoses) {
  TempDir dir;
  writeAmp(dir / "in.amp", 50);
  std::string bytes = readBytes(dir / "in.amp");
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), bytes.size());
  for (int s = 0; s < 50; ++s) {
    v[s * 72 + 6 * 2 + 3] = std::nanf("");  // channel 3: NaN
    for (int k = 0; k < 6; ++k) v[s * 72 + 6 * 4 + k] = 0;  // channel 5: dead
  }
  std::ofstream(dir / "bad.amp", std::ios::binary).write(reinterpret_cast<const char*>(v.data()), v.size() * 4);
  const CliResult r = runEmalive(dir, {"solve", (dir / "bad.amp").string(), (dir / "out.pos").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto pos = readPos(dir / "out.pos");
  ASSERT_EQ(pos.size(), 50u * 12);
  for (int s = 0; s < 50; ++s) {
    for (int c : {2, 4}) {
      EXPECT_EQ(pos[s * 12 + c].extra, -1.0f);
      EXPECT_TRUE(std::isnan(pos[s * 12 + c].x_mm));
    }
    EXPECT_EQ(pos[s * 12].extra, 1.0f);
  }
}

TEST(SolveCli, CalibrationFactorsAndPolarityComeFromTheConfig) {
  TempDir dir;
  std::vector<Vec6> cf(12, Vec6::Ones());
  cf[1] << 0.9, 1.1, 1.05, 0.95, 1.02, -0.98;  // channel 2, transmitter 6 reversed
  const auto truth = writeAmp(dir / "in.amp", 100, cf);
  std::ofstream(dir / "cfg.json") << R"({"polarity": "new",
    "calibration": [{"channel": 2, "factors": [0.9, 1.1, 1.05, 0.95, 1.02, 0.98], "polarity": "+++++-"}],
    "solver": {"max_speed_mm_per_s": 2000}})";
  ASSERT_EQ(runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "cal.pos").string(), "--config",
                      (dir / "cfg.json").string()}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "raw.pos").string()}).code, 0);
  const auto cal = readPos(dir / "cal.pos"), raw = readPos(dir / "raw.pos");
  double worst_cal = 0;
  int raw_good = 0;
  for (int s = 0; s < 100; ++s) {
    const auto& r = cal[s * 12 + 1];
    ASSERT_TRUE(std::isfinite(r.x_mm)) << "sample " << s;
    worst_cal = std::max(worst_cal, (Vec3(r.x_mm, r.y_mm, r.z_mm) - truth[s * 12 + 1].p_mm).norm());
    const auto& q = raw[s * 12 + 1];
    raw_good += std::isfinite(q.x_mm) && (Vec3(q.x_mm, q.y_mm, q.z_mm) - truth[s * 12 + 1].p_mm).norm() < 0.01;
  }
  EXPECT_LT(worst_cal, 0.001);
  EXPECT_EQ(raw_good, 0) << "without the calibration channel 2 should not fit exactly";
}

TEST(SolveCli, BadInputsExitWithClearErrors) {
  TempDir dir;
  writeAmp(dir / "in.amp", 5);
  std::ofstream(dir / "typo.json") << R"({"solver": {"rms_chek": 3}})";
  CliResult r = runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "o.pos").string(), "--config",
                          (dir / "typo.json").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rms_chek"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("typo.json"), std::string::npos) << r.err;
  std::ofstream(dir / "broken.json") << "{\"solver\": ";
  r = runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "o.pos").string(), "--config", (dir / "broken.json").string()});
  EXPECT_EQ(r.code, 1);
  std::ofstream(dir / "invalid.json") << R"({"solver": {"rms_fail": -1}})";
  r = runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "o.pos").string(), "--config", (dir / "invalid.json").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rms_fail"), std::string::npos) << r.err;
  // A truncated .amp (not whole frames).
  std::ofstream(dir / "short.amp", std::ios::binary) << "abcdef";
  r = runEmalive(dir, {"solve", (dir / "short.amp").string(), (dir / "o.pos").string()});
  EXPECT_EQ(r.code, 1);
  r = runEmalive(dir, {"solve", (dir / "in.amp").string(), (dir / "o.pos").string(), "--layout", "mngu0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--head-corrected"), std::string::npos) << r.err;
}

// With --head-corrected every sensor is re-expressed in the head frame: the reference coils then
// stay put although the simulated head drifts by millimetres in the Autokal frame.
TEST(SolveCli, HeadCorrectedOutputHoldsTheReferenceCoilsStill) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", dir.path().string(), "--seconds", "20", "--seed", "5"}).code, 0);
  const CliResult r = runEmalive(dir, {"solve", (dir / "0001.amp").string(), (dir / "o.pos").string(), "--head-corrected",
                                (dir / "h.pos").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto autokal = readPos(dir / "o.pos"), head = readPos(dir / "h.pos");
  ASSERT_EQ(autokal.size(), head.size());
  ASSERT_EQ(head.size(), 4000u * 12);
  // mngu0 layout (config/layouts/mngu0.json): channel 7 behind the left ear, 10 on the upper
  // incisors, which is the head frame's origin.
  const int kLeftEar = 6, kUpperIncisor = 9;
  auto spread = [](const std::vector<protocol::PosRecord>& v, int c) {
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (std::size_t s = 0; s < v.size() / 12; ++s) {
      const Vec3 p(v[s * 12 + c].x_mm, v[s * 12 + c].y_mm, v[s * 12 + c].z_mm);
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    return (hi - lo).maxCoeff();
  };
  EXPECT_GT(spread(autokal, kLeftEar), 1.0) << "the simulated head should drift";
  // The per-sample head fit report: a header line and one line per sample, all fitted.
  std::istringstream report(readBytes(dir / "h.pos.headfit.tsv"));
  std::string line;
  std::getline(report, line);
  EXPECT_EQ(line, "sample\tfitted\tresidual_mm\tmax_residual_mm\treferences_used\tflagged");
  int lines = 0;
  while (std::getline(report, line)) {
    std::istringstream f(line);
    int sample = -1, fitted = 0, used = 0;
    double rms = -1, max = -1;
    std::string flagged;
    f >> sample >> fitted >> rms >> max >> used >> flagged;
    ASSERT_EQ(sample, lines) << line;
    EXPECT_EQ(fitted, 1) << line;
    EXPECT_LT(rms, 0.5) << line;
    EXPECT_EQ(used, 4) << line;  // ears, nose bridge, upper incisor
    ++lines;
  }
  EXPECT_EQ(lines, 4000);
  EXPECT_LT(spread(head, kLeftEar), 0.5);
  for (std::size_t s = 0; s < head.size() / 12; ++s) {
    const auto& ui = head[s * 12 + kUpperIncisor];
    ASSERT_LT(Vec3(ui.x_mm, ui.y_mm, ui.z_mm).norm(), 0.5) << "sample " << s;
    ASSERT_EQ(ui.extra, autokal[s * 12 + kUpperIncisor].extra) << "status is copied";
  }
}

// `convert IN.amp OUT.bvh` solves first, then writes the BVH; no temporary file is left behind.
TEST(SolveCli, ConvertSolvesAmplitudesIntoBvh) {
  TempDir dir;
  writeAmp(dir / "in.amp", 50);
  const CliResult r = runEmalive(dir, {"convert", (dir / "in.amp").string(), (dir / "out.bvh").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string bvh = readBytes(dir / "out.bvh");
  EXPECT_EQ(bvh.rfind("HIERARCHY", 0), 0u);
  EXPECT_NE(bvh.find("Frames: 50"), std::string::npos);
  EXPECT_NE(bvh.find("Frame Time: 0.005"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.bvh.solving.pos"));
}

TEST(SolveCli, RealDemoTrialMatchesTapadmOnChannelOne) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.pos");
  TempDir dir;
  const auto demo = sharedDataDir() / "ag500-tapadm-demo";
  ASSERT_EQ(runEmalive(dir, {"solve", (demo / "0001.amp").string(), (dir / "o.pos").string(), "--rate", "25", "--threads",
                      "4"}).code, 0);
  const auto ours = readPos(dir / "o.pos"), ref = readPos(demo / "0001.pos");
  ASSERT_EQ(ours.size(), ref.size());
  int same = 0;
  for (std::size_t s = 0; s < ref.size() / 12; ++s) {
    const auto& a = ours[s * 12];
    const auto& b = ref[s * 12];
    if (s < 7) {
      EXPECT_EQ(a.extra, 0.0f) << "sample " << s + 1 << " must be failed";
    }
    if (b.extra != 1.0f || !(b.rms < 50)) continue;  // compare where TAPADM converged with rms < 50
    const double d = (Vec3(a.x_mm, a.y_mm, a.z_mm) - Vec3(b.x_mm, b.y_mm, b.z_mm)).norm();
    if (d < 1) {
      ++same;
      EXPECT_LT(d, 0.01) << "sample " << s + 1;
    }
  }
  EXPECT_GT(same, 190);
}

}  // namespace
}  // namespace emalive::test
