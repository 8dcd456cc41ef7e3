// `emalive simulate`, `emalive biteplate` and `emalive palate` as a user runs them: the built
// binary end to end on simulated sessions (and on the real AG501 sweep for --from-pos).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/core/model/ag500_model.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/sim/session_simulator.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<float>> readAmp(const std::filesystem::path& p) {
  protocol::AmpStreamReader r(p.string(), protocol::SweepFormat::Ag500Amp, {true, 0});
  std::vector<std::vector<float>> v;
  std::vector<float> f(72);
  while (r.next(f.data())) v.push_back(f);
  return v;
}

std::vector<std::vector<protocol::PosRecord>> readPos(const std::filesystem::path& p) {
  protocol::PosStreamReader r(p.string());
  std::vector<std::vector<protocol::PosRecord>> v;
  std::vector<protocol::PosRecord> f(r.header().channels);
  while (r.next(f.data())) v.push_back(f);
  return v;
}

// |amplitude - model(truth)| for every value; truth read back from float32 .pos.
void expectAmplitudesAreTheModelOfTheTruth(const std::filesystem::path& dir, double tol, int channels = 12) {
  const auto amp = readAmp(dir / "0001.amp");
  const auto pos = readPos(dir / "0001.truth.pos");
  ASSERT_EQ(amp.size(), pos.size());
  const core::Ag500Model model;
  double worst = 0;
  for (std::size_t s = 0; s < amp.size(); ++s)
    for (int c = 0; c < channels; ++c) {
      const auto& r = pos[s][c];
      if (std::isnan(r.x_mm)) continue;
      const core::Vec6 a = model.amplitudes(core::Vec3(r.x_mm, r.y_mm, r.z_mm), core::axisFromAngles_deg(r.phi_deg, r.theta_deg));
      for (int t = 0; t < 6; ++t) worst = std::max(worst, std::abs(amp[s][6 * c + t] - a[t]));
    }
  // float32 storage: positions to ~4e-6 mm and angles to ~4e-6 deg move amplitudes by < 1e-6.
  EXPECT_LT(worst, tol);
}

TEST(CliSimulate, WritesAmplitudesTruthLayoutAndSession) {
  TempDir dir;
  const auto out = dir / "s";
  CliResult r = runEmalive(dir, {"simulate", out.string(), "--seconds", "3", "--seed", "4", "--noise", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::filesystem::file_size(out / "0001.amp"), 600u * 288u);
  EXPECT_EQ(std::filesystem::file_size(out / "0001.truth.pos"), 600u * 336u);
  const core::SensorLayout l = core::layoutFromJson(slurp(out / "layout.json"), "layout.json");
  EXPECT_EQ(l.name, "mngu0");
  EXPECT_EQ(l.channelCount(), 12);
  const auto session = nlohmann::json::parse(slurp(out / "session.json"));
  EXPECT_EQ(session["samples"], 600);
  EXPECT_EQ(session["seed"], 4);
  expectAmplitudesAreTheModelOfTheTruth(out, 1e-6);
  for (const auto& rec : readPos(out / "0001.truth.pos")) {
    for (const auto& c : rec) {
      ASSERT_EQ(c.rms, 0.f);
      ASSERT_EQ(c.extra, 0.f);
    }
  }
}

TEST(CliSimulate, IsByteIdenticalForASeed) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "a").string(), "--seconds", "2", "--seed", "9"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "b").string(), "--seconds", "2", "--seed", "9"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "c").string(), "--seconds", "2", "--seed", "10"}).code, 0);
  EXPECT_EQ(slurp(dir / "a/0001.amp"), slurp(dir / "b/0001.amp"));
  EXPECT_EQ(slurp(dir / "a/0001.truth.pos"), slurp(dir / "b/0001.truth.pos"));
  EXPECT_NE(slurp(dir / "a/0001.amp"), slurp(dir / "c/0001.amp"));
}

TEST(CliSimulate, NoiseHasTheRequestedDigits) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "n").string(), "--seconds", "5", "--noise", "2.5"}).code, 0);
  const auto amp = readAmp(dir / "n/0001.amp");
  const auto pos = readPos(dir / "n/0001.truth.pos");
  const core::Ag500Model model;
  double sq = 0;
  long n = 0;
  for (std::size_t s = 0; s < amp.size(); ++s)
    for (int c = 0; c < 12; ++c) {
      const auto& r = pos[s][c];
      const core::Vec6 a = model.amplitudes(core::Vec3(r.x_mm, r.y_mm, r.z_mm), core::axisFromAngles_deg(r.phi_deg, r.theta_deg));
      for (int t = 0; t < 6; ++t) sq += std::pow((amp[s][6 * c + t] - a[t]) * 2500.0, 2), ++n;
    }
  EXPECT_NEAR(std::sqrt(sq / n), 2.5, 4 * 2.5 * std::sqrt(0.5 / n));
}

TEST(CliSimulate, AcceptsLayoutsByNameAndFileAndRejectsBadOnes) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "g").string(), "--seconds", "1", "--layout", "ag501-greek"}).code, 0);
  EXPECT_EQ(core::layoutFromJson(slurp(dir / "g/layout.json"), "x").name, "ag501-greek");
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "f").string(), "--seconds", "1", "--layout", (dir / "g/layout.json").string()}).code, 0);
  EXPECT_EQ(slurp(dir / "g/0001.amp"), slurp(dir / "f/0001.amp"));
  CliResult r = runEmalive(dir, {"simulate", (dir / "x").string(), "--layout", "nosuchlayout"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown layout"), std::string::npos);
  std::ofstream(dir / "bad.json") << R"({"channels":[{"name":"a","role":"nose","rest_position_mm":[0,0,0],"rest_axis":[1,0,0]}]})";
  r = runEmalive(dir, {"simulate", (dir / "x").string(), "--layout", (dir / "bad.json").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("channels[0].role"), std::string::npos) << r.err;
  EXPECT_EQ(runEmalive(dir, {"simulate", (dir / "x").string(), "--map", "1:1"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"simulate", (dir / "x").string(), "--kind", "dance"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"simulate"}).code, 2);
}

TEST(CliSimulate, FromPosSynthesisesTheRealAg501Sweep) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  TempDir dir;
  const std::string src = (sharedDataDir() / "ag501-greek/0021.pos").string();
  CliResult r = runEmalive(dir, {"simulate", "--from-pos", src, (dir / "g").string(), "--noise", "0", "--layout", "ag501-greek"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto session = nlohmann::json::parse(slurp(dir / "g/session.json"));
  EXPECT_EQ(session["rate_hz"], 250.0);
  EXPECT_EQ(session["map"].size(), 8u);  // channels 9-16 of the AG501 file are empty
  const double sx = session["offset_mm"][0], sy = session["offset_mm"][1], sz = session["offset_mm"][2];
  const auto truth = readPos(dir / "g/0001.truth.pos");
  const auto source = readPos(src);
  ASSERT_EQ(truth.size(), source.size());
  EXPECT_EQ(truth.size(), 5021u);
  for (std::size_t s = 0; s < truth.size(); s += 97)
    for (int c = 0; c < 8; ++c) {
      EXPECT_NEAR(truth[s][c].x_mm, source[s][c].x_mm + sx, 1e-4);
      EXPECT_NEAR(truth[s][c].y_mm, source[s][c].y_mm + sy, 1e-4);
      EXPECT_NEAR(truth[s][c].z_mm, source[s][c].z_mm + sz, 1e-4);
      // The head lands in the AG500 measurement volume.
      EXPECT_LT(std::hypot(truth[s][c].x_mm, truth[s][c].y_mm, truth[s][c].z_mm), 130.0);
    }
  expectAmplitudesAreTheModelOfTheTruth(dir / "g", 1e-6, 8);
  const auto amp = readAmp(dir / "g/0001.amp");
  for (int c = 8; c < 12; ++c) {
    EXPECT_EQ(amp[100][6 * c], 0.f) << "unmapped channel " << c + 1 << " reads as dead";
    EXPECT_TRUE(std::isnan(truth[100][c].x_mm));
  }
  // A custom map and offset.
  r = runEmalive(dir, {"simulate", "--from-pos", src, (dir / "m").string(), "--map", "5:1,3:2", "--offset", "0,40,50"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t2 = readPos(dir / "m/0001.truth.pos");
  EXPECT_NEAR(t2[10][0].y_mm, source[10][4].y_mm + 40, 1e-4);
  EXPECT_NEAR(t2[10][1].z_mm, source[10][2].z_mm + 50, 1e-4);
  EXPECT_TRUE(std::isnan(t2[10][2].x_mm));
  EXPECT_EQ(runEmalive(dir, {"simulate", "--from-pos", src, (dir / "m").string(), "--map", "5:1,3:1"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"simulate", "--from-pos", src, (dir / "m").string(), "--map", "17:1"}).code, 2);
}

TEST(CliBiteplate, FindsTheSimulatedOcclusalFrame) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "bp").string(), "--kind", "biteplate", "--seconds", "5", "--noise", "0"}).code, 0);
  CliResult r = runEmalive(dir, {"biteplate", (dir / "bp/0001.truth.pos").string(), "--out", (dir / "hf.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto hf = nlohmann::json::parse(slurp(dir / "hf.json"));
  EXPECT_EQ(hf["definition"], "biteplate");
  const double expect[3][3] = {{0, 0, 0}, {-40, 20, 0}, {-40, -20, 0}};
  const char* names[3] = {"biteplate_front", "biteplate_left", "biteplate_right"};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(hf["landmarks_mm"][names[k]][i].get<double>(), expect[k][i], 1e-3);
  EXPECT_EQ(hf["references"].size(), 4u);
  EXPECT_LT(hf["quality"]["plate_spread_mm"].get<double>(), 1e-3);
  // Usage errors: no plate roles in a speech layout, a reference as a plate sensor.
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "sp").string(), "--seconds", "1"}).code, 0);
  EXPECT_EQ(runEmalive(dir, {"biteplate", (dir / "sp/0001.truth.pos").string(), "--out", (dir / "x.json").string()}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"biteplate", (dir / "sp/0001.truth.pos").string(), "--out", (dir / "x.json").string(), "--front", "7",
                      "--left", "2", "--right", "3"}).code, 2);
}

TEST(CliBiteplate, SolvesAmplitudeSweepsWithNoise) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "bp").string(), "--kind", "biteplate", "--seconds", "4", "--noise", "1"}).code, 0);
  CliResult r = runEmalive(dir, {"biteplate", (dir / "bp/0001.amp").string(), "--out", (dir / "hf.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto hf = nlohmann::json::parse(slurp(dir / "hf.json"));
  EXPECT_TRUE(hf["quality"]["solved_from_amplitudes"].get<bool>());
  const double expect[3][3] = {{0, 0, 0}, {-40, 20, 0}, {-40, -20, 0}};
  const char* names[3] = {"biteplate_front", "biteplate_left", "biteplate_right"};
  double worst = 0;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(hf["landmarks_mm"][names[k]][i].get<double>() - expect[k][i]));
  // 800 samples of ~0.1-0.3 mm noise each: the mean is good to a few hundredths of a millimetre.
  EXPECT_LT(worst, 0.1);
  RecordProperty("biteplate_worst_landmark_error_mm", std::to_string(worst));
}

TEST(CliPalate, TracesTheSimulatedPalateInTheHeadFrame) {
  TempDir dir;
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "pal").string(), "--kind", "palate", "--seconds", "24", "--noise", "0", "--seed", "3"}).code, 0);
  CliResult r = runEmalive(dir, {"palate", (dir / "pal/0001.truth.pos").string(), "--sensor", "1", "--out", (dir / "p.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto pj = nlohmann::json::parse(slurp(dir / "p.json"));
  EXPECT_EQ(pj["format"], "emalive-palate");
  EXPECT_EQ(pj["sensor"], 1);
  core::SimOptions o;
  o.kind = core::SweepKind::PalateTrace;
  const core::SessionSimulator sim(core::mngu0Layout(), o);
  const core::PalateShape& shape = sim.vocalTract().palate();
  const double xmin = pj["x_min_mm"], xmax = pj["x_max_mm"];
  double worst = 0;
  for (const auto& p : pj["points_mm"]) {
    const double x = p[0], z = p[2];
    if (x < xmax - 3 && x > xmin + 3) worst = std::max(worst, std::abs(z - shape.zAtX(x)));
  }
  EXPECT_LT(worst, 0.15);
  EXPECT_GT(pj["points_mm"].size(), 40u);
  // With a bite-plate head frame instead: the contour comes out in occlusal coordinates.
  ASSERT_EQ(runEmalive(dir, {"simulate", (dir / "bp").string(), "--kind", "biteplate", "--seconds", "2", "--noise", "0", "--seed", "3"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"biteplate", (dir / "bp/0001.truth.pos").string(), "--out", (dir / "hf.json").string()}).code, 0);
  r = runEmalive(dir, {"palate", (dir / "pal/0001.truth.pos").string(), "--sensor", "1", "--out", (dir / "p2.json").string(),
                "--head-frame", (dir / "hf.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto p2 = nlohmann::json::parse(slurp(dir / "p2.json"));
  EXPECT_EQ(p2["head_frame"], "biteplate");
  const Eigen::Isometry3d T_plate_head = sim.vocalTract().bitePlate().T_head_plate.inverse();
  // The first contour point in plate coordinates equals the reference-rule one carried through
  // the known plate pose.
  const auto& a = pj["points_mm"][5];
  const Eigen::Vector3d expected = T_plate_head * Eigen::Vector3d(a[0], a[1], a[2]);
  double best = 1e9;
  for (const auto& p : p2["points_mm"]) best = std::min(best, (Eigen::Vector3d(p[0], p[1], p[2]) - expected).norm());
  EXPECT_LT(best, 0.6);  // resampled at 1 mm along a rotated x grid: the nearest point is within half a step
  // Errors: a reference coil as the trace sensor; a channel outside the sweep.
  EXPECT_EQ(runEmalive(dir, {"palate", (dir / "pal/0001.truth.pos").string(), "--sensor", "7", "--out", (dir / "x.json").string()}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"palate", (dir / "pal/0001.truth.pos").string(), "--sensor", "13", "--out", (dir / "x.json").string()}).code, 2);
}

}  // namespace
}  // namespace emalive::test
