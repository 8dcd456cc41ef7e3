// The writers behind `emalive animate` (protocol/anim/): the GLB container and its morph/node
// animation on a tiny mesh, read back byte by byte; the mesh sequence folder and its index;
// inconsistent input rejected.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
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

// Frame f moves vertex 3 up by f cm; normals stay.
void frameOf(std::size_t f, std::vector<std::array<float, 3>>& pos, std::vector<std::array<float, 3>>& nrm) {
  const protocol::GlbMesh m = tetra("t");
  pos = m.positions;
  nrm = m.normals;
  pos[3][2] += 0.01f * static_cast<float>(f);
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
  GlbAnimation a;
  a.times_s = {0.0, 0.02, 0.04};
  a.morph_base = tetra("tongue");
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
  const std::uint64_t bytes = protocol::writeAnimatedGlb(path, a, frameOf);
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
  ASSERT_EQ(prim["targets"].size(), 3u);
  // Target 2: vertex 3 moved by 2 cm in z (the float32 difference frame - base); min/max given.
  const std::vector<float> t2 = p.floats(prim["targets"][2]["POSITION"].get<int>());
  const float moved = (1.0f + 0.01f * 2.0f) - 1.0f;
  EXPECT_EQ(t2[11], moved);
  EXPECT_EQ(d["accessors"][prim["targets"][2]["POSITION"].get<int>()]["max"][2].get<float>(), moved);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(t2[i], 0.0f);
  const json& anim = d["animations"][0];
  ASSERT_EQ(anim["samplers"].size(), 3u);
  const int input = anim["samplers"][0]["input"].get<int>();
  for (const json& s : anim["samplers"]) EXPECT_EQ(s["input"].get<int>(), input);
  const std::vector<float> times = p.floats(input);
  EXPECT_EQ(times, (std::vector<float>{0.0f, 0.02f, 0.04f}));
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
  GlbAnimation a;
  a.morph_base = tetra("tongue");
  EXPECT_THROW(protocol::writeAnimatedGlb(path, a, frameOf), std::invalid_argument);  // no frames
  a.times_s = {0.0, 0.0};
  EXPECT_THROW(protocol::writeAnimatedGlb(path, a, frameOf), std::invalid_argument);  // not increasing
  a.times_s = {0.0, 0.1};
  a.morph_base.normals.pop_back();
  EXPECT_THROW(protocol::writeAnimatedGlb(path, a, frameOf), std::invalid_argument);
  a.morph_base = tetra("tongue");
  a.rigid.push_back({tetra("mandible"), {protocol::GlbPose{}}});  // one pose for two frames
  EXPECT_THROW(protocol::writeAnimatedGlb(path, a, frameOf), std::invalid_argument);
  a.rigid.clear();
  EXPECT_THROW(protocol::writeAnimatedGlb((dir / "no/such/dir/x.glb").string(), a, frameOf), protocol::FormatError);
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
