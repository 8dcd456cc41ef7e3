// RigStage builds the collision fields on a thread of its own: the rig runs without collision
// at once, the collider is installed at the first frame after the build, and destroying the
// stage while the build runs cancels it (no hang, nothing leaked: ASan/TSan run this too).
#include "server/daemon/rig_stage.hpp"

#include <gtest/gtest.h>

#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "tests/test_support.hpp"

#include <fstream>

namespace emalive::server {
namespace {

core::SensorLayout mngu0() { return *core::builtinLayout("mngu0"); }

// Coils at the default rig's bind pose (rig sensors by name), everything else missing.
std::vector<PipelinePose> bindCoils(const core::SensorLayout& layout) {
  const core::rig::RigDescription d =
      core::rig::assets::defaultRigDescription(core::rig::assets::makeDemoAssets());
  std::vector<PipelinePose> coils(layout.channels.size());
  for (std::size_t c = 0; c < layout.channels.size(); ++c)
    for (const auto& [name, p] : d.bind_pose_mm)
      if (name == layout.channels[c].name) {
        coils[c].status = protocol::CoilStatus::Ok;
        coils[c].pos_mm = Eigen::Vector3d(p[0], p[1], p[2]);
        coils[c].axis = Eigen::Vector3d::UnitX();
      }
  return coils;
}

TEST(RigStage, CollisionIsInstalledAtTheFirstFrameAfterItsBuild) {
  const core::SensorLayout layout = mngu0();
  RigStage stage(layout);
  auto coils = bindCoils(layout);
  const protocol::MeshFrame rest = stage.evaluate(coils);  // streams before the fields exist
  EXPECT_FALSE(rest.tongue_xyz.empty());
  stage.waitForCollisionBuild();
  EXPECT_FALSE(stage.collisionActive());  // not before the next frame
  stage.evaluate(coils);
  EXPECT_TRUE(stage.collisionActive());
}

TEST(RigStage, DestroyingTheStageCancelsARunningBuild) {
  const core::SensorLayout layout = mngu0();
  for (int i = 0; i < 3; ++i) {
    RigStage stage(layout);  // destroyed at once: the build is cancelled and joined
    EXPECT_FALSE(stage.collisionActive());
  }
}

TEST(RigStage, ALayoutWithoutTheRigsCoilsIsAClearError) {
  core::SensorLayout layout = mngu0();
  for (auto& ch : layout.channels)
    if (ch.name == "T2") {
      ch.name = "tongue_2";
      ch.role = core::SensorRole::Other;
    }
  try {
    RigStage stage(layout);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'T2' (role tongue_blade)"), std::string::npos) << e.what();
  }
}

// The rig's coil names are those of the mngu0 layout; another layout's channels are found by
// role (an AG501's TT, TB, TD, a Wave's), in any order.
TEST(RigStage, FindsTheRigsCoilsByRoleInAnotherLayout) {
  core::SensorLayout layout;
  layout.name = "other";
  auto add = [&](const char* name, core::SensorRole role) {
    core::SensorSpec s;
    s.name = name;
    s.role = role;
    layout.channels.push_back(s);
  };
  add("REF", core::SensorRole::RefNoseBridge);
  add("JAW", core::SensorRole::Jaw);
  add("TD", core::SensorRole::TongueDorsum);
  add("TB", core::SensorRole::TongueBlade);
  add("TT", core::SensorRole::TongueTip);
  RigStage stage(layout);
  // The default rig reads its coils in the order of its hooks (T3, T2, T1), then the jaw.
  std::vector<std::string> found;
  for (int c : stage.coilChannels()) found.push_back(layout.channels[static_cast<std::size_t>(c)].name);
  EXPECT_EQ(found, (std::vector<std::string>{"TD", "TB", "TT", "JAW"}));
}

TEST(RigStage, RigFileWithoutCollisionHasNoBuild) {
  // config/rigs/mngu0.json with collision turned off and its meshes by absolute path.
  std::ifstream in(test::sourceDir() / "config/rigs/mngu0.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string assets = (test::sourceDir() / "config/assets/").string();
  for (std::size_t at; (at = text.find("../assets/")) != std::string::npos;) text.replace(at, 10, assets);
  const std::string on = "\"enabled\": true,\n    \"meshes\"";
  ASSERT_NE(text.find(on), std::string::npos);
  text.replace(text.find(on), on.size(), "\"enabled\": false,\n    \"meshes\"");
  test::TempDir dir;
  const auto path = dir.path() / "no-collision.json";
  std::ofstream(path) << text;
  const core::SensorLayout layout = mngu0();
  RigStage stage(layout, {}, path.string());
  stage.waitForCollisionBuild();  // returns at once: nothing to wait for
  stage.evaluate(bindCoils(layout));
  EXPECT_FALSE(stage.collisionActive());
}

}  // namespace
}  // namespace emalive::server
