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

std::vector<std::string> mngu0Names() {
  const core::SensorLayout layout = *core::builtinLayout("mngu0");
  std::vector<std::string> names;
  for (const auto& c : layout.channels) names.push_back(c.name);
  return names;
}

// Coils at the default rig's bind pose (rig sensors by name), everything else missing.
std::vector<protocol::CoilPose> bindCoils(const std::vector<std::string>& names) {
  const core::rig::RigDescription d =
      core::rig::assets::defaultRigDescription(core::rig::assets::makeDemoAssets());
  std::vector<protocol::CoilPose> coils(names.size());
  for (std::size_t c = 0; c < names.size(); ++c)
    for (const auto& [name, p] : d.bind_pose_mm)
      if (name == names[c]) {
        coils[c].status = protocol::CoilStatus::Ok;
        for (int k = 0; k < 3; ++k) coils[c].pos_mm[k] = static_cast<float>(p[k]);
      }
  return coils;
}

TEST(RigStage, CollisionIsInstalledAtTheFirstFrameAfterItsBuild) {
  const auto names = mngu0Names();
  RigStage stage(names);
  auto coils = bindCoils(names);
  const protocol::MeshFrame rest = stage.evaluate(coils);  // streams before the fields exist
  EXPECT_FALSE(rest.tongue_xyz.empty());
  stage.waitForCollisionBuild();
  EXPECT_FALSE(stage.collisionActive());  // not before the next frame
  stage.evaluate(coils);
  EXPECT_TRUE(stage.collisionActive());
}

TEST(RigStage, DestroyingTheStageCancelsARunningBuild) {
  const auto names = mngu0Names();
  for (int i = 0; i < 3; ++i) {
    RigStage stage(names);  // destroyed at once: the build is cancelled and joined
    EXPECT_FALSE(stage.collisionActive());
  }
}

TEST(RigStage, ALayoutWithoutTheRigsCoilsIsAClearError) {
  std::vector<std::string> names = mngu0Names();
  for (std::string& n : names)
    if (n == "T2") n = "tongue_2";
  try {
    RigStage stage(names);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'T2'"), std::string::npos) << e.what();
  }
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
  const auto names = mngu0Names();
  RigStage stage(names, {}, path.string());
  stage.waitForCollisionBuild();  // returns at once: nothing to wait for
  stage.evaluate(bindCoils(names));
  EXPECT_FALSE(stage.collisionActive());
}

}  // namespace
}  // namespace emalive::server
