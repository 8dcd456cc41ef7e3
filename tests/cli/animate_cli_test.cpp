// `emalive animate` as a user runs it: simulated sessions (.amp and its truth .pos) rendered to an
// animated .glb and to PLY/OBJ sequences; the .glb read back byte by byte, by three.js's own
// GLTFLoader (when web-client/node_modules/three and node exist) and by Blender's importer (when
// blender exists); bad inputs give the documented exit codes and name what is wrong.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "protocol/mesh/mesh_file.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using nlohmann::json;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command (which redirects its own stdout) with stderr captured.
CliResult runCommand(const std::filesystem::path& err, const std::string& cmd) {
  const int status = std::system((cmd + " 2>" + shellQuote(err.string())).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, "", slurp(err)};
}

// A .glb split into its JSON and BIN chunks (asserting the container is well formed).
struct Glb {
  json doc;
  std::string bin;

  template <typename T>
  std::vector<T> accessor(int index) const {
    const json& a = doc["accessors"][index];
    const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
    const std::size_t comps = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : a["type"] == "VEC4" ? 4 : 0;
    const std::size_t offset = v.value("byteOffset", 0) + a.value("byteOffset", 0);
    const std::size_t count = a["count"].get<std::size_t>() * comps;
    EXPECT_LE(offset + count * sizeof(T), v.value("byteOffset", 0) + v["byteLength"].get<std::size_t>());
    std::vector<T> out(count);
    std::memcpy(out.data(), bin.data() + offset, count * sizeof(T));
    return out;
  }
};

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

Glb readGlb(const std::filesystem::path& p) {
  const std::string bytes = slurp(p);
  Glb g;
  EXPECT_GE(bytes.size(), 28u);
  if (bytes.size() < 28) return g;
  EXPECT_EQ(u32(bytes, 0), 0x46546C67u);  // "glTF"
  EXPECT_EQ(u32(bytes, 4), 2u);
  EXPECT_EQ(u32(bytes, 8), bytes.size());
  const std::uint32_t json_len = u32(bytes, 12);
  EXPECT_EQ(u32(bytes, 16), 0x4E4F534Au);  // "JSON"
  EXPECT_EQ(json_len % 4, 0u);
  g.doc = json::parse(bytes.substr(20, json_len));
  const std::size_t bin_at = 20 + json_len;
  const std::uint32_t bin_len = u32(bytes, bin_at);
  EXPECT_EQ(u32(bytes, bin_at + 4), 0x004E4942u);  // "BIN\0"
  EXPECT_EQ(bin_at + 8 + bin_len, bytes.size());
  g.bin = bytes.substr(bin_at + 8, bin_len);
  EXPECT_GE(g.bin.size(), g.doc["buffers"][0]["byteLength"].get<std::size_t>());
  return g;
}

struct CsvRow {
  std::uint64_t frame = 0, sample = 0;
  double time_s = 0;
  std::string file;
  double jaw_angle_deg = 0;
};

std::vector<CsvRow> readFramesCsv(const std::filesystem::path& p) {
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("frame,sample,time_s,file,jaw_angle_deg,", 0), 0u) << line;
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    CsvRow r;
    std::string cell;
    std::getline(l, cell, ',');
    r.frame = std::stoull(cell);
    std::getline(l, cell, ',');
    r.sample = std::stoull(cell);
    std::getline(l, cell, ',');
    r.time_s = std::stod(cell);
    std::getline(l, r.file, ',');
    std::getline(l, cell, ',');
    r.jaw_angle_deg = std::stod(cell);
    rows.push_back(r);
  }
  return rows;
}

// The default rig's bind-pose mesh (mm, head frame): the rig evaluated at its own bind pose,
// i.e. the rest tongue after the collision pass (when the rig file enables one).
const core::rig::TriMesh& restTongue() {
  static const core::rig::TriMesh t = [] {
    const auto path = sourceDir() / "config/rigs/mngu0.json";
    const core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(path);
    core::rig::Rig rig = core::rig::io::makeRig(loaded, path.string());
    core::rig::RigFrame frame = rig.makeFrame();
    rig.evaluate(rig.bindPose(), frame);
    return core::rig::TriMesh{frame.tongue_pos_mm, frame.tongue_normals, loaded.tongue.triangles};
  }();
  return t;
}

double maxDistanceToRest_mm(const protocol::Mesh& m) {
  const auto& rest = restTongue().positions_mm;
  EXPECT_EQ(m.positions.size(), static_cast<std::size_t>(rest.cols()));
  double worst = 0;
  for (std::size_t i = 0; i < m.positions.size() && i < static_cast<std::size_t>(rest.cols()); ++i)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(double(m.positions[i][k]) - rest(k, Eigen::Index(i))));
  return worst;
}

// The default rig without its collision pass, written into `dir`: its pushes are not continuous
// in the coil positions (issue 5), which makes the frames' offsets nearly full-rank, so no small
// basis meets 0.05 mm with it (docs/animate.md); without it K ≈ 16–32 does.
std::string rigWithoutCollision(const std::filesystem::path& dir) {
  nlohmann::json rig = json::parse(slurp(sourceDir() / "config/rigs/mngu0.json"));
  if (rig.contains("collision")) rig["collision"]["enabled"] = false;
  for (auto& [key, file] : rig["meshes"].items())
    file = (sourceDir() / "config/rigs" / file.get<std::string>()).lexically_normal().string();
  std::ofstream(dir / "rig.json") << rig.dump();
  return (dir / "rig.json").string();
}

// One simulated 2 s mngu0 session (200 Hz, head drift) shared by the tests.
class AnimateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const CliResult r = runEmalive(dir_->path(), {"simulate", (*dir_ / "s").string(), "--seconds", "2", "--seed", "5"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string session(const char* name) { return (*dir_ / "s" / name).string(); }
  static TempDir* dir_;
  TempDir tmp_;
};
TempDir* AnimateCli::dir_ = nullptr;

// The tongue of frame f as the .glb defines it: base + Σ_t weights[f][t] · target_t (glTF
// metres), returned in mm in the head frame (head (x, y, z) = glTF (z, x, y)).
struct GlbTongue {
  std::vector<float> base, weights;
  std::vector<std::vector<float>> targets;
  std::size_t vertices() const { return base.size() / 3; }
  std::array<double, 3> vertexMm(std::size_t f, std::size_t i) const {
    std::array<double, 3> g{base[3 * i], base[3 * i + 1], base[3 * i + 2]};
    for (std::size_t t = 0; t < targets.size(); ++t)
      for (int k = 0; k < 3; ++k) g[k] += double(weights[f * targets.size() + t]) * targets[t][3 * i + k];
    return {g[2] * 1e3, g[0] * 1e3, g[1] * 1e3};
  }
};

GlbTongue glbTongue(const Glb& g) {
  GlbTongue t;
  const json& prim = g.doc["meshes"][0]["primitives"][0];
  t.base = g.accessor<float>(prim["attributes"]["POSITION"].get<int>());
  for (const json& target : prim["targets"]) t.targets.push_back(g.accessor<float>(target["POSITION"].get<int>()));
  const json& anim = g.doc["animations"][0];
  for (const json& c : anim["channels"])
    if (c["target"]["path"] == "weights") t.weights = g.accessor<float>(anim["samplers"][c["sampler"].get<int>()]["output"].get<int>());
  return t;
}

// The worst vertex distance (mm) between a .glb frame and the exact mesh of that frame.
double worstFrameError_mm(const GlbTongue& t, std::size_t f, const protocol::Mesh& exact) {
  EXPECT_EQ(exact.positions.size(), t.vertices());
  double worst = 0;
  for (std::size_t i = 0; i < t.vertices() && i < exact.positions.size(); ++i) {
    const auto p = t.vertexMm(f, i);
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (p[k] - exact.positions[i][k]) * (p[k] - exact.positions[i][k]);
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

// The bound of the morph basis plus float32 rounding (glTF metres, PLY millimetres: ~1e-5 mm).
constexpr double kBasisBoundMm = 0.05 + 1e-4;

// Renders the session to .glb and to PLY with the rig `rig_args`, checks the .glb's structure and
// every frame against the exact PLY frames; returns {worst error measured, worst error reported}.
std::pair<double, double> checkGlbAgainstExactFrames(const std::filesystem::path& tmp, const std::string& pos,
                                                     const std::vector<std::string>& rig_args) {
  const auto out = tmp / "s.glb";
  const auto seq = tmp / "seq";
  std::vector<std::string> args = {"animate", pos, out.string(), "--bind-samples", "1"};
  args.insert(args.end(), rig_args.begin(), rig_args.end());
  const CliResult r = runEmalive(tmp, args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("morph basis: mean + "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("worst vertex error"), std::string::npos) << r.err;
  args[2] = seq.string() + "/";
  EXPECT_EQ(runEmalive(tmp, args).code, 0);
  const Glb g = readGlb(out);
  const json& d = g.doc;
  EXPECT_EQ(d["asset"]["version"], "2.0");
  EXPECT_EQ(d["asset"]["generator"].get<std::string>().rfind("emalive", 0), 0u);
  EXPECT_FALSE(d["scenes"][0]["name"].get<std::string>().empty());
  EXPECT_EQ(d["nodes"].size(), 3u);
  if (d["nodes"].size() != 3u) return {1e9, 0};
  EXPECT_EQ(d["nodes"][0]["name"], "tongue");
  EXPECT_EQ(d["nodes"][1]["name"], "maxilla");
  EXPECT_EQ(d["nodes"][2]["name"], "mandible");

  // 400 samples at 200 Hz, default --rate 50: every 4th sample, 100 frames, last at 1.98 s.
  const json& anim = d["animations"][0];
  const int time_acc = anim["samplers"][0]["input"].get<int>();
  const std::vector<float> times = g.accessor<float>(time_acc);
  const std::size_t frames = times.size();
  EXPECT_EQ(frames, 100u);
  for (std::size_t f = 0; f < frames; ++f) EXPECT_NEAR(times[f], f * 4 / 200.0, 1e-6) << f;
  EXPECT_NEAR(d["accessors"][time_acc]["max"][0].get<double>(), 1.98, 1e-6);
  for (const json& s : anim["samplers"]) EXPECT_EQ(s["input"], time_acc);

  // A small basis: the mean (weight 1 in every frame) and K components, K as the extras say.
  const GlbTongue t = glbTongue(g);
  const json& extras = d["meshes"][0]["extras"];
  const std::size_t targets = t.targets.size();
  EXPECT_GE(targets, 2u);
  EXPECT_EQ(extras["targetNames"].size(), targets);
  EXPECT_EQ(extras["targetNames"][0], "mean");
  EXPECT_EQ(extras["components"].get<std::size_t>(), targets - 1);
  EXPECT_EQ(t.weights.size(), frames * targets);
  if (t.weights.size() != frames * targets) return {1e9, 0};
  for (std::size_t f = 0; f < frames; ++f) EXPECT_EQ(t.weights[f * targets], 1.0f) << f;

  // Base = the rig's bind-pose tongue in metres, glTF axes (x left, y up, z front = head y, z, x).
  const auto& rest = restTongue();
  EXPECT_EQ(t.base.size(), static_cast<std::size_t>(rest.vertexCount()) * 3);
  for (Eigen::Index i = 0; i < rest.positions_mm.cols(); i += 97) {
    EXPECT_NEAR(t.base[3 * i + 0], rest.positions_mm(1, i) * 1e-3, 1e-7);
    EXPECT_NEAR(t.base[3 * i + 1], rest.positions_mm(2, i) * 1e-3, 1e-7);
    EXPECT_NEAR(t.base[3 * i + 2], rest.positions_mm(0, i) * 1e-3, 1e-7);
  }
  // Every frame within the bound of the exact rig output (the PLY sequence); bound to sample 0,
  // frame 0 is the rest mesh, later frames move the tongue by millimetres.
  const auto rows = readFramesCsv(seq / "frames.csv");
  EXPECT_EQ(rows.size(), frames);
  double worst = 0, most = 0;
  for (std::size_t f = 0; f < frames && f < rows.size(); ++f) {
    const protocol::Mesh exact = protocol::readMeshFile(seq / rows[f].file);
    worst = std::max(worst, worstFrameError_mm(t, f, exact));
    if (f == 0) {
      EXPECT_LT(maxDistanceToRest_mm(exact), 1e-3);
    }
    most = std::max(most, maxDistanceToRest_mm(exact));
  }
  EXPECT_GT(most, 1.0);
  const double reported = extras["max_error_mm"].get<double>();
  // What it reports is what it does (up to float32 rounding); a miss of the bound is said.
  EXPECT_NEAR(worst, reported, 1e-3);
  if (reported > 0.05) {
    EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  }
  return {worst, reported};
}

TEST_F(AnimateCli, PosToGlbReconstructsEveryFrameWithinTheBoundAtItsTimeStamp) {
  const auto [worst, reported] =
      checkGlbAgainstExactFrames(tmp_.path(), session("0001.truth.pos"), {"--rig", rigWithoutCollision(tmp_.path())});
  EXPECT_LE(worst, kBasisBoundMm);
  EXPECT_LE(reported, 0.05);
  const std::size_t targets = readGlb(tmp_ / "s.glb").doc["meshes"][0]["primitives"][0]["targets"].size();
  EXPECT_LT(targets, 40u);  // of 100 frames
}

TEST_F(AnimateCli, WithTheCollisionPassTheReportedErrorIsTheTrueOne) {
  // The default rig (collision on): whatever K it takes, the reported worst error is measured.
  const auto [worst, reported] = checkGlbAgainstExactFrames(tmp_.path(), session("0001.truth.pos"), {});
  EXPECT_GT(worst, 0.0);
  EXPECT_GT(reported, 0.0);
}



TEST_F(AnimateCli, ATighterBoundNeedsMoreComponents) {
  const auto loose = tmp_ / "loose.glb", tight = tmp_ / "tight.glb";
  const std::string rig = rigWithoutCollision(tmp_.path());
  ASSERT_EQ(runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), loose.string(), "--rig", rig, "--max-error-mm", "0.2"}).code, 0);
  ASSERT_EQ(runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), tight.string(), "--rig", rig, "--max-error-mm", "0.01"}).code, 0);
  const json a = readGlb(loose).doc["meshes"][0]["extras"], b = readGlb(tight).doc["meshes"][0]["extras"];
  EXPECT_LT(a["components"].get<int>(), b["components"].get<int>());
  EXPECT_LE(a["max_error_mm"].get<double>(), 0.2);
  EXPECT_LE(b["max_error_mm"].get<double>(), 0.01);
  // A cap that cannot meet the bound: written, and said so.
  const CliResult r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "cap.glb").string(), "--rig",
                                               rig, "--max-error-mm", "0.01", "--max-components", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_EQ(readGlb(tmp_ / "cap.glb").doc["meshes"][0]["extras"]["components"], 2);
}

TEST(AnimateGlbSize, GrowsLinearlyWithTheSession) {
  // 10 s and 20 s at the default 50 Hz: 500 and 1000 frames. One target per frame made the
  // second ~4× the first (frames² weights); the basis keeps it near 2× at most. (The rig
  // without collision: the basis meets the bound, in 3 passes.)
  TempDir tmp;
  const std::string rig = rigWithoutCollision(tmp.path());
  std::map<int, std::uintmax_t> bytes;
  std::map<int, std::size_t> targets;
  for (int seconds : {10, 20}) {
    const auto dir = tmp / ("s" + std::to_string(seconds));
    ASSERT_EQ(runEmalive(tmp.path(), {"simulate", dir.string(), "--seconds", std::to_string(seconds), "--seed", "7"}).code, 0);
    const auto glb = tmp / ("s" + std::to_string(seconds) + ".glb");
    const CliResult r = runEmalive(tmp.path(), {"animate", (dir / "0001.truth.pos").string(), glb.string(), "--rig", rig});
    ASSERT_EQ(r.code, 0) << r.err;
    bytes[seconds] = std::filesystem::file_size(glb);
    const Glb g = readGlb(glb);
    targets[seconds] = g.doc["meshes"][0]["primitives"][0]["targets"].size();
    EXPECT_LE(g.doc["meshes"][0]["extras"]["max_error_mm"].get<double>(), 0.05);
  }
  EXPECT_LT(double(bytes[20]), 2.2 * double(bytes[10])) << bytes[10] << " -> " << bytes[20];
  // The whole difference is explained by the layout: 24 bytes per vertex per target, and per
  // frame one weight per target, a time stamp and a mandible pose (3 + 4 floats), plus the
  // JSON of the extra targets' accessors (< 400 bytes each).
  const double v = restTongue().vertexCount();
  auto predicted = [&](int seconds) { return targets[seconds] * 24 * v + 50.0 * seconds * (4.0 * targets[seconds] + 32); };
  const double targets_added = std::abs(double(targets[20]) - double(targets[10]));
  EXPECT_NEAR(double(bytes[20]) - double(bytes[10]), predicted(20) - predicted(10), 400 * targets_added + 4096)
      << bytes[10] << " -> " << bytes[20] << " bytes, " << targets[10] << " -> " << targets[20] << " targets";
}

TEST_F(AnimateCli, AmpToPlySequenceCoversEverySampleAndStartsAtTheBindPose) {
  const auto out = tmp_ / "frames";
  const CliResult r =
      runEmalive(tmp_.path(), {"animate", session("0001.amp"), out.string() + "/", "--rate", "0", "--bind-samples", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("400 frames"), std::string::npos) << r.err;
  const auto rows = readFramesCsv(out / "frames.csv");
  ASSERT_EQ(rows.size(), 400u);
  for (std::size_t f = 0; f < rows.size(); ++f) {
    EXPECT_EQ(rows[f].frame, f);
    EXPECT_EQ(rows[f].sample, f);
    EXPECT_NEAR(rows[f].time_s, f / 200.0, 1e-6);
  }
  EXPECT_EQ(rows[0].file, "tongue_000000.ply");
  EXPECT_EQ(rows[0].jaw_angle_deg, 0.0);
  EXPECT_TRUE(std::filesystem::exists(out / "maxilla.ply"));
  EXPECT_TRUE(std::filesystem::exists(out / "mandible.ply"));
  const protocol::Mesh first = protocol::readMeshFile(out / rows[0].file);
  EXPECT_EQ(first.normals.size(), first.positions.size());
  EXPECT_LT(maxDistanceToRest_mm(first), 1e-3);
  double most = 0, jaw = 0;
  for (std::size_t f = 50; f < rows.size(); f += 50) {
    most = std::max(most, maxDistanceToRest_mm(protocol::readMeshFile(out / rows[f].file)));
    jaw = std::max(jaw, std::abs(rows[f].jaw_angle_deg));
  }
  EXPECT_GT(most, 1.0);
  EXPECT_GT(jaw, 0.1);
}

TEST_F(AnimateCli, AmpAndItsTruthGiveNearlyTheSameTongue) {
  // The solved .amp and the simulator's ground truth drive the rig to tongues that agree within
  // the solver's error (~0.1 mm on a noise-1 simulation) at every 10th frame. The rig's own
  // hinge for both (fitted to 2 s of noisy solved jaw positions it may not be fitted at all), and
  // the default rig without its collision pass, whose pushes are not continuous in the coil
  // positions (0.15 mm apart coils gave tongues up to 5.6 mm apart; reported on issue 5).
  const std::string rig_file = rigWithoutCollision(tmp_.path());
  const CliResult a = runEmalive(tmp_.path(), {"animate", session("0001.amp"), (tmp_ / "a").string() + "/", "--rate", "20",
                                        "--no-hinge-fit", "--rig", rig_file});
  ASSERT_EQ(a.code, 0) << a.err;
  const CliResult t = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "t").string() + "/", "--rate",
                                        "20", "--no-hinge-fit", "--rig", rig_file});
  ASSERT_EQ(t.code, 0) << t.err;
  const auto rows = readFramesCsv(tmp_ / "a" / "frames.csv");
  ASSERT_EQ(rows.size(), 40u);
  ASSERT_EQ(readFramesCsv(tmp_ / "t" / "frames.csv").size(), 40u);
  double worst = 0;
  for (std::size_t f = 0; f < rows.size(); f += 10) {
    const auto ma = protocol::readMeshFile(tmp_ / "a" / rows[f].file), mt = protocol::readMeshFile(tmp_ / "t" / rows[f].file);
    ASSERT_EQ(ma.positions.size(), mt.positions.size());
    for (std::size_t i = 0; i < ma.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(ma.positions[i][k] - mt.positions[i][k])));
  }
  EXPECT_LT(worst, 0.5);
}

TEST_F(AnimateCli, ObjSequence) {
  const auto out = tmp_ / "obj";
  const CliResult r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), out.string() + "/", "--obj", "--rate", "10"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = readFramesCsv(out / "frames.csv");
  ASSERT_EQ(rows.size(), 20u);
  EXPECT_EQ(rows[19].file, "tongue_000019.obj");
  EXPECT_NEAR(rows[19].time_s, 1.9, 1e-6);
  const protocol::Mesh m = protocol::readMeshFile(out / rows[19].file);
  EXPECT_EQ(m.positions.size(), static_cast<std::size_t>(restTongue().vertexCount()));
  EXPECT_EQ(m.triangles.size(), static_cast<std::size_t>(restTongue().triangleCount()));
}

TEST_F(AnimateCli, ThreeJsGltfLoaderPlaysTheAnimation) {
  const std::string three_dir = [] {
    const char* env = std::getenv("EMALIVE_THREE_DIR");
    return env && *env ? std::string(env) : (sourceDir() / "web-client").string();
  }();
  if (!std::filesystem::exists(std::filesystem::path(three_dir) / "node_modules/three") ||
      std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no node_modules/three in " << three_dir
                 << " (set EMALIVE_THREE_DIR, or run web-client/scripts/build.sh) or no node";
  const auto glb = tmp_ / "s.glb";
  const auto seq = tmp_ / "seq";
  ASSERT_EQ(runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), glb.string(), "--rate", "25"}).code, 0);
  ASSERT_EQ(runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), seq.string() + "/", "--rate", "25"}).code, 0);
  const auto rows = readFramesCsv(seq / "frames.csv");
  ASSERT_EQ(rows.size(), 50u);
  const std::size_t frame = 37;
  std::ostringstream time;
  time.precision(17);
  time << rows[frame].time_s;
  const CliResult r = runCommand(tmp_ / "node.txt", "node " + shellQuote((sourceDir() / "tests/cli/animate_threejs_check.mjs").string()) +
                                                        " " + shellQuote(three_dir) + " " + shellQuote(glb.string()) + " " +
                                                        std::to_string(frame) + " " + time.str() + " > " +
                                                        shellQuote((tmp_ / "out.json").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json out = json::parse(slurp(tmp_ / "out.json"));
  const int v = restTongue().vertexCount();
  EXPECT_EQ(out["meshes"]["tongue"]["vertices"], v);
  EXPECT_EQ(out["meshes"]["tongue"]["normals"], v);
  EXPECT_EQ(out["meshes"]["tongue"]["triangles"], restTongue().triangleCount());
  const std::size_t targets = readGlb(glb).doc["meshes"][0]["primitives"][0]["targets"].size();
  EXPECT_EQ(out["meshes"]["tongue"]["morph_targets"], targets);
  EXPECT_EQ(out["meshes"]["tongue"]["morph_normals"], targets);
  EXPECT_EQ(out["meshes"]["mandible"]["morph_targets"], 0);
  EXPECT_GT(out["meshes"]["maxilla"]["vertices"].get<int>(), 0);
  ASSERT_EQ(out["animations"].size(), 1u);
  EXPECT_NEAR(out["animations"][0]["duration"].get<double>(), rows.back().time_s, 1e-6);
  EXPECT_NEAR(out["influence_of_mean"].get<double>(), 1.0, 1e-6);  // target 0, weight 1 throughout
  // three.js's morphed vertices at the frame's time = the PLY frame (mm, head frame) within the
  // basis's bound, every vertex.
  const protocol::Mesh m = protocol::readMeshFile(seq / rows[frame].file);
  const json& p = out["tongue_vertices"];
  ASSERT_EQ(p.size(), 3 * m.positions.size());
  double worst = 0;
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const double dx = p[3 * i + 0].get<double>() * 1e3 - m.positions[i][1];
    const double dy = p[3 * i + 1].get<double>() * 1e3 - m.positions[i][2];
    const double dz = p[3 * i + 2].get<double>() * 1e3 - m.positions[i][0];
    worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  // Within the bound, or within what the summary reported when the bound was missed.
  EXPECT_LE(worst, std::max(0.05, readGlb(glb).doc["meshes"][0]["extras"]["max_error_mm"].get<double>()) + 1e-4);
}

TEST_F(AnimateCli, BlenderImportsTheGlb) {
  if (!std::filesystem::exists("/usr/bin/blender") && std::system("blender --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "blender not installed (Debian package 'blender'); skipping the Blender import check";
  const auto glb = tmp_ / "b.glb";
  ASSERT_EQ(runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), glb.string(), "--rate", "10"}).code, 0);
  const CliResult r = runCommand(tmp_ / "blender_err.txt",
                                 "blender -b --factory-startup --python " +
                                     shellQuote((sourceDir() / "tests/cli/animate_blender_check.py").string()) + " -- " +
                                     shellQuote(glb.string()) + " 1 > " + shellQuote((tmp_ / "blender.txt").string()));
  const std::string text = slurp(tmp_ / "blender.txt");
  ASSERT_EQ(r.code, 0) << r.err << text;
  std::map<std::string, std::pair<int, int>> objects;
  double start = -1, end = -1, fps = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag, name;
    l >> tag;
    if (tag == "OBJECT") {
      int v = 0, k = 0;
      l >> name >> v >> k;
      objects[name] = {v, k};
    } else if (tag == "RANGE") {
      l >> start >> end >> fps;
    }
  }
  ASSERT_EQ(objects.count("tongue"), 1u) << text;
  EXPECT_EQ(objects["tongue"].first, restTongue().vertexCount()) << text;
  // One shape key per morph target (the mean and the basis).
  EXPECT_EQ(objects["tongue"].second, static_cast<int>(readGlb(glb).doc["meshes"][0]["primitives"][0]["targets"].size())) << text;
  EXPECT_EQ(objects.count("mandible"), 1u) << text;
  EXPECT_EQ(objects.count("maxilla"), 1u) << text;
  ASSERT_GT(fps, 0) << text;
  EXPECT_NEAR((end - start) / fps, 1.9, 1.0 / fps) << text;  // frames 0..19 at 10 Hz
}

TEST_F(AnimateCli, BadInputsNameWhatIsWrong) {
  // Missing input: data error naming the file.
  CliResult r = runEmalive(tmp_.path(), {"animate", (tmp_ / "nope.pos").string(), (tmp_ / "o.glb").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nope.pos"), std::string::npos) << r.err;
  // Unknown output kind: usage error naming it.
  r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "o.fbx").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("o.fbx"), std::string::npos) << r.err;
  // Input that is no session file.
  std::ofstream(tmp_ / "junk.xyz") << "not a sweep\n";
  r = runEmalive(tmp_.path(), {"animate", (tmp_ / "junk.xyz").string(), (tmp_ / "o.glb").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("junk.xyz"), std::string::npos) << r.err;
  // --obj with a .glb, a malformed --map item, a --map naming an unknown rig sensor.
  r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "o.glb").string(), "--obj"});
  EXPECT_EQ(r.code, 2);
  r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "o.glb").string(), "--map", "T1"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("RIG=SESSION"), std::string::npos) << r.err;
  r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "o.glb").string(), "--map", "T9=T1"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'T9'"), std::string::npos) << r.err;
  // --bind-from outside the session.
  r = runEmalive(tmp_.path(), {"animate", session("0001.truth.pos"), (tmp_ / "o.glb").string(), "--bind-from", "400"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--bind-from"), std::string::npos) << r.err;
}

TEST_F(AnimateCli, SessionWithOtherSensorNamesNeedsAMap) {
  // An AG501-greek-layout session names its tongue coils TT/TD/TB and has no jaw coil.
  const auto sim = tmp_ / "greek";
  ASSERT_EQ(runEmalive(tmp_.path(), {"simulate", sim.string(), "--seconds", "1", "--layout", "ag501-greek"}).code, 0);
  const std::string pos = (sim / "0001.truth.pos").string();
  CliResult r = runEmalive(tmp_.path(), {"animate", pos, (tmp_ / "g.glb").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'T3'"), std::string::npos) << r.err;  // the rig's first sensor
  EXPECT_NE(r.err.find("--map"), std::string::npos) << r.err;
  r = runEmalive(tmp_.path(), {"animate", pos, (tmp_ / "g.glb").string(), "--map", "T1=TT,T2=TD,T3=TB"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'jaw'"), std::string::npos) << r.err;
  r = runEmalive(tmp_.path(), {"animate", pos, (tmp_ / "g").string() + "/", "--map", "T1=TT,T2=TD,T3=TB,jaw=-", "--rate", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = readFramesCsv(tmp_ / "g" / "frames.csv");
  EXPECT_GT(rows.size(), 100u);
  for (const CsvRow& row : rows) EXPECT_EQ(row.jaw_angle_deg, 0.0);  // jaw held at rest
  r = runEmalive(tmp_.path(), {"animate", pos, (tmp_ / "g.glb").string(), "--map", "T1=XX"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'XX'"), std::string::npos) << r.err;
}

TEST(AnimateRealData, Ag501GreekSweepWithAMap) {
  // The real AG501 sweep (250 Hz, 16 channels, TT/TD/TB, no jaw coil), head-corrected by its
  // reference glasses, through the mngu0 rig with the tongue coils renamed.
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  TempDir tmp;
  const auto out = tmp / "g";
  const CliResult r = runEmalive(tmp.path(), {"animate", (sharedDataDir() / "ag501-greek/0021.pos").string(), out.string() + "/",
                                       "--layout", "ag501-greek", "--map", "T1=TT,T2=TD,T3=TB,jaw=-", "--rate", "10"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = readFramesCsv(out / "frames.csv");
  ASSERT_EQ(rows.size(), 201u);  // 5021 samples, every 25th
  for (std::size_t f = 0; f < rows.size(); ++f) {
    EXPECT_EQ(rows[f].sample, 25 * f);
    EXPECT_NEAR(rows[f].time_s, 25 * f / 250.0, 1e-6);
    EXPECT_EQ(rows[f].jaw_angle_deg, 0.0);
  }
  double most = 0;
  for (std::size_t f = 0; f < rows.size(); f += 20)
    most = std::max(most, maxDistanceToRest_mm(protocol::readMeshFile(out / rows[f].file)));
  EXPECT_GT(most, 2.0);  // the sweeps move the tongue by millimetres
}

}  // namespace
}  // namespace emalive::test
