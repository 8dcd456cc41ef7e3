#include "protocol/format_error.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

using namespace emalive::core::rig;
using emalive::protocol::FormatError;

namespace {
std::string demoJson() {
  io::RigFile f{assets::demoRigDescription(), "tongue.ply", "", ""};
  return io::writeRigFile(f);
}
void expectError(const std::string& text, const std::string& what) {
  try {
    io::parseRigFile(text, "r.json");
    FAIL() << "expected an error about " << what;
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "r.json");
  }
}
std::string edited(const std::function<void(nlohmann::json&)>& f) {
  nlohmann::json j = nlohmann::json::parse(demoJson());
  f(j);
  return j.dump();
}
}  // namespace

TEST(RigFile, WriteThenParseGivesTheSameDescription) {
  const RigDescription d = assets::demoRigDescription();
  const io::RigFile back = io::parseRigFile(demoJson());
  EXPECT_EQ(back.tongue_mesh, "tongue.ply");
  EXPECT_EQ(back.rig.curve.points_mm, d.curve.points_mm);
  EXPECT_EQ(back.rig.curve.order, d.curve.order);
  EXPECT_EQ(back.rig.curve.jaw_carried, d.curve.jaw_carried);
  ASSERT_EQ(back.rig.hooks.size(), d.hooks.size());
  for (std::size_t i = 0; i < d.hooks.size(); ++i) {
    EXPECT_EQ(back.rig.hooks[i].sensor, d.hooks[i].sensor);
    EXPECT_EQ(back.rig.hooks[i].points, d.hooks[i].points);
    EXPECT_EQ(back.rig.hooks[i].strength, d.hooks[i].strength);
  }
  EXPECT_EQ(back.rig.chain.bone_count, d.chain.bone_count);
  EXPECT_EQ(back.rig.envelope.falloff_mm, d.envelope.falloff_mm);
  EXPECT_EQ(back.rig.jaw.pivot_mm, d.jaw.pivot_mm);
  EXPECT_EQ(back.rig.bind_pose_mm.size(), d.bind_pose_mm.size());
  EXPECT_EQ(io::writeRigFile(back), demoJson());
}

TEST(RigFile, ErrorsNameTheKeyPath) {
  expectError("{\"format\": \"emalive-rig\",", "r.json at byte");
  expectError(edited([](auto& j) { j["hooks"][1]["falloff"] = "gaussian"; }), "hooks[1].falloff");
  expectError(edited([](auto& j) { j["hooks"][2]["points"][0] = 17; }), "hooks[2].points[0]");
  expectError(edited([](auto& j) { j["curve"]["order"] = "four"; }), "curve.order: an integer");
  expectError(edited([](auto& j) { j["curve"]["points"][3] = {1, 2}; }), "curve.points[3]");
  expectError(edited([](auto& j) { j["chain"]["stretch"] = "elastic"; }), "chain.stretch");
  expectError(edited([](auto& j) { j["chain"]["bonez"] = 3; }), "chain.bonez: a known key");
  expectError(edited([](auto& j) { j.erase("meshes"); }), "meshes: a value (required");
  expectError(edited([](auto& j) { j["bind_pose"].erase("T2"); }), "bind_pose.T2");
  expectError(edited([](auto& j) { j["jaw"] = {{"hinge", "given"}}; }), "jaw.pivot_mm");
  expectError(edited([](auto& j) { j["envelope"]["max_influences"] = 5; }),
              "envelope.max_influences");
  expectError(edited([](auto& j) { j["format"] = "blender"; }), "format");
}

TEST(RigFile, LoadReadsMeshesRelativeToTheRigFile) {
  emalive::test::TempDir dir;
  std::filesystem::create_directories(dir / "rigs");
  std::filesystem::create_directories(dir / "meshes");
  const assets::DemoAssets a = assets::makeDemoAssets();
  emalive::protocol::writeMeshFile(dir / "meshes/t.obj", io::toMesh(a.tongue));
  io::RigFile f{a.rig, "../meshes/t.obj", "", ""};
  std::ofstream(dir / "rigs/r.json") << io::writeRigFile(f);
  const io::LoadedRig loaded = io::loadRigFile(dir / "rigs/r.json");
  EXPECT_EQ(loaded.tongue.vertexCount(), a.tongue.vertexCount());
  EXPECT_EQ(loaded.maxilla.vertexCount(), 0);
  Rig rig = io::makeRig(loaded, "r.json");
  EXPECT_TRUE(rig.isBound());
  // A missing mesh file is named.
  f.tongue_mesh = "../meshes/none.ply";
  std::ofstream(dir / "rigs/r.json") << io::writeRigFile(f);
  try {
    io::loadRigFile(dir / "rigs/r.json");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("none.ply"), std::string::npos) << e.what();
  }
}
