// The writers behind `emalive animate` (protocol/anim/): the GLB container, its morph targets,
// weights and node animation on a tiny mesh, read back byte by byte; the mesh sequence folder and its index;
// inconsistent input rejected.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "protocol/anim/glb_writer.hpp"
#include "protocol/anim/mesh_sequence_writer.hpp"
#include "protocol/format_error.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using nlohmann::json;
using protocol::GlbAnimation;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

protocol::GlbMesh tetra(const std::string& name) {
  protocol::GlbMesh m;
  m.name = name;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.normals = {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

// A tetrahedron animation: target "lift" moves vertex 3 up by 1 cm, target "tilt" turns its
// normal; frame f has weights (0.5 f, 1 - f).
GlbAnimation tetraAnimation(std::vector<double> times) {
  GlbAnimation a;
  a.times_s = std::move(times);
  a.morph_base = tetra("tongue");
  protocol::GlbMorphTarget lift{"lift", std::vector<std::array<float, 3>>(4, {0, 0, 0}),
                                std::vector<std::array<float, 3>>(4, {0, 0, 0})};
  lift.positions[3][2] = 0.01f;
  protocol::GlbMorphTarget tilt = lift;
  tilt.name = "tilt";
  tilt.positions[3][2] = 0;
  tilt.normals[3] = {0.1f, 0, 0};
  a.morph_targets = {lift, tilt};
  for (std::size_t f = 0; f < a.times_s.size(); ++f) {
    a.morph_weights.push_back(0.5f * static_cast<float>(f));
    a.morph_weights.push_back(1.0f - static_cast<float>(f));
  }
  return a;
}

struct Parsed {
  json doc;
  std::string bin;
  std::vector<float> floats(int accessor) const {
    const json& a = doc["accessors"][accessor];
    const json& v = doc["bufferViews"][a["bufferView"].get<int>()];
    const int n = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : 4;
    std::vector<float> out(a["count"].get<std::size_t>() * n);
    std::memcpy(out.data(), bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), out.size() * 4);
    return out;
  }
};

Parsed parse(const std::string& bytes) {
  Parsed p;
  std::uint32_t json_len = 0, bin_len = 0;
  std::memcpy(&json_len, bytes.data() + 12, 4);
  p.doc = json::parse(bytes.substr(20, json_len));
  std::memcpy(&bin_len, bytes.data() + 20 + json_len, 4);
  p.bin = bytes.substr(28 + json_len, bin_len);
  return p;
}

TEST(GlbWriter, MorphTargetsAndNodeChannelsShareTheTimeStamps) {
  TempDir dir;
  GlbAnimation a = tetraAnimation({0.0, 0.02, 0.04});
  a.morph_extras = {{"components", 1}, {"max_error_mm", 0.01}};
  protocol::GlbRigidNode jaw{tetra("mandible"), {}};
  for (int f = 0; f < 3; ++f) {
    protocol::GlbPose p;
    p.translation = {0, -0.001f * f, 0};
    p.rotation = f == 2 ? std::array<float, 4>{0, 0, 0, -1} : std::array<float, 4>{0, 0, 0, 1};  // same rotation, other sign
    jaw.poses.push_back(p);
  }
  a.rigid.push_back(jaw);
  a.rigid.push_back({tetra("maxilla"), {}});
  const auto path = (dir / "a.glb").string();
  const std::uint64_t bytes = protocol::writeAnimatedGlb(path, a);
  const std::string file = slurp(path);
  ASSERT_EQ(bytes, file.size());
  EXPECT_EQ(file.size() % 4, 0u);
  const Parsed p = parse(file);
  const json& d = p.doc;
  EXPECT_EQ(d["asset"]["generator"], "emalive");
  ASSERT_EQ(d["nodes"].size(), 3u);
  EXPECT_EQ(d["nodes"][1]["name"], "mandible");
  EXPECT_FALSE(d["nodes"][2].contains("translation"));  // static node
  const json& prim = d["meshes"][0]["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), 2u);
  EXPECT_EQ(d["meshes"][0]["extras"]["targetNames"], json({"lift", "tilt"}));
  EXPECT_EQ(d["meshes"][0]["extras"]["max_error_mm"], 0.01);
  // Target 0: vertex 3 moved by 1 cm in z; min/max given. Target 1: vertex 3's normal tilted.
  const std::vector<float> t0 = p.floats(prim["targets"][0]["POSITION"].get<int>());
  EXPECT_EQ(t0[11], 0.01f);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(t0[i], 0.0f);
  EXPECT_EQ(d["accessors"][prim["targets"][0]["POSITION"].get<int>()]["max"][2].get<float>(), 0.01f);
  EXPECT_EQ(d["accessors"][prim["targets"][0]["POSITION"].get<int>()]["min"][2].get<float>(), 0.0f);
  EXPECT_EQ(p.floats(prim["targets"][1]["NORMAL"].get<int>())[9], 0.1f);
  // Every accessor has a bufferView of its own (no byteStride needed), 4-byte aligned.
  std::set<int> views;
  for (const json& acc : d["accessors"]) EXPECT_TRUE(views.insert(acc["bufferView"].get<int>()).second);
  for (const json& v : d["bufferViews"]) {
    EXPECT_EQ(v["byteOffset"].get<std::size_t>() % 4, 0u);
    EXPECT_FALSE(v.contains("byteStride"));
  }
  const json& anim = d["animations"][0];
  ASSERT_EQ(anim["samplers"].size(), 3u);
  const int input = anim["samplers"][0]["input"].get<int>();
  for (const json& s : anim["samplers"]) EXPECT_EQ(s["input"].get<int>(), input);
  const std::vector<float> times = p.floats(input);
  EXPECT_EQ(times, (std::vector<float>{0.0f, 0.02f, 0.04f}));
  // The weights: frames × targets, frame-major.
  for (const json& c : anim["channels"]) {
    if (c["target"]["path"] == "weights") {
      EXPECT_EQ(p.floats(anim["samplers"][c["sampler"].get<int>()]["output"].get<int>()),
                (std::vector<float>{0.0f, 1.0f, 0.5f, 0.0f, 1.0f, -1.0f}));
    }
  }
  // Rotation kept on one hemisphere: (0,0,0,-1) written as (0,0,0,1).
  for (const json& c : anim["channels"])
    if (c["target"]["path"] == "rotation") {
      const std::vector<float> q = p.floats(anim["samplers"][c["sampler"].get<int>()]["output"].get<int>());
      ASSERT_EQ(q.size(), 12u);
      EXPECT_EQ(q[11], 1.0f);
    }
}

TEST(GlbWriter, RejectsInconsistentAnimations) {
  TempDir dir;
  const auto path = (dir / "bad.glb").string();
  auto rejects = [&](const GlbAnimation& a, const std::string& what) {
    try {
      protocol::writeAnimatedGlb(path, a);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  rejects(tetraAnimation({}), "no frames");
  rejects(tetraAnimation({0.0, 0.0}), "strictly increasing");
  GlbAnimation a = tetraAnimation({0.0, 0.1});
  a.morph_base.normals.pop_back();
  rejects(a, "one normal per vertex");
  a = tetraAnimation({0.0, 0.1});
  a.morph_targets[1].positions.pop_back();
  rejects(a, "morph target 'tilt'");
  a = tetraAnimation({0.0, 0.1});
  a.morph_weights.pop_back();
  rejects(a, "frames × targets = 4");
  a = tetraAnimation({0.0, 0.1});
  a.morph_targets.clear();
  a.morph_weights.clear();
  rejects(a, "at least one morph target");
  a = tetraAnimation({0.0, 0.1});
  a.rigid.push_back({tetra("mandible"), {protocol::GlbPose{}}});  // one pose for two frames
  rejects(a, "one pose per frame");
  a.rigid.clear();
  EXPECT_THROW(protocol::writeAnimatedGlb((dir / "no/such/dir/x.glb").string(), a), protocol::FormatError);
}

TEST(MeshSequenceWriter, OneFilePerFrameAndAnIndex) {
  TempDir dir;
  const auto out = dir / "seq";
  protocol::Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}};
  {
    protocol::MeshSequenceWriter w(out, protocol::SequenceFormat::Ply, "tongue", 3, {"a"});
    for (int f = 0; f < 3; ++f) {
      m.positions[0][0] = static_cast<float>(f);
      w.write(m, 10 + f, 0.05 * f, {0.5 * f});
    }
    EXPECT_THROW(w.write(m, 13, 0.15), std::invalid_argument);  // extra value missing
    w.close();
    EXPECT_EQ(w.frames(), 3u);
  }
  EXPECT_EQ(slurp(out / "frames.csv"),
            "frame,sample,time_s,file,a\n0,10,0.000000,tongue_000000.ply,0\n1,11,0.050000,tongue_000001.ply,0.5\n"
            "2,12,0.100000,tongue_000002.ply,1\n");
  const protocol::Mesh back = protocol::readMeshFile(out / "tongue_000002.ply");
  EXPECT_EQ(back.positions[0][0], 2.0f);
  EXPECT_EQ(back.normals.size(), 3u);
  EXPECT_EQ(slurp(out / "tongue_000000.ply").rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  protocol::MeshSequenceWriter big(dir / "big", protocol::SequenceFormat::Obj, "f", 12345678);
  EXPECT_EQ(big.fileName(7), "f_00000007.obj");
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(protocol::MeshSequenceWriter(dir / "file", protocol::SequenceFormat::Ply), protocol::FormatError);
}

}  // namespace
}  // namespace emalive::test
