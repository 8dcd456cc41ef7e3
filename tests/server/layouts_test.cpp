// The shipped sensor layouts (config/layouts): each loads by name, names the coils the default
// rig and the head correction need by role, and builds the whole stage pipeline. The wave
// layouts carry a 6-DOF head reference. Layout files read dof and coil_axis, and reject bad ones.
#include "server/daemon/layout_files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "server/core/sim/sensor_layout_json.hpp"
#include "server/daemon/rig_stage.hpp"
#include "server/daemon/stages/head_stage.hpp"
#include "server/daemon/stages/stage_pipeline.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

struct LayoutDirEnv {
  LayoutDirEnv() { setenv("EMALIVE_LAYOUT_DIR", (test::sourceDir() / "config/layouts").c_str(), 1); }
};

const char* const kShipped[] = {"ag501-12", "ag501-16", "ag501-24", "wave-8", "wave-16"};

TEST(ShippedLayouts, LoadByNameWithTheirChannelCounts) {
  LayoutDirEnv env;
  const std::map<std::string, int> count = {{"ag501-12", 12}, {"ag501-16", 16}, {"ag501-24", 24}, {"wave-8", 8}, {"wave-16", 16}};
  for (const char* name : kShipped) {
    const core::SensorLayout l = loadSensorLayout(name);
    EXPECT_EQ(l.name, name);
    EXPECT_EQ(l.channelCount(), count.at(name)) << name;
    for (core::SensorRole role : {core::SensorRole::TongueTip, core::SensorRole::TongueBlade,
                                  core::SensorRole::TongueDorsum, core::SensorRole::Jaw,
                                  core::SensorRole::UpperLip, core::SensorRole::LowerLip})
      EXPECT_GE(l.findRole(role), 0) << name << " lacks " << core::roleName(role);
    EXPECT_FALSE(l.referenceChannels().empty()) << name;
  }
  const auto known = knownLayoutNames();
  for (const char* name : kShipped) EXPECT_NE(std::find(known.begin(), known.end(), name), known.end()) << name;
}

TEST(ShippedLayouts, TheWaveLayoutsHaveASixDofHeadReference) {
  LayoutDirEnv env;
  for (const char* name : {"wave-8", "wave-16"}) {
    const core::SensorLayout l = loadSensorLayout(name);
    HeadStage head(l, std::nullopt);
    ASSERT_GE(head.sixDofReference(), 0) << name;
    EXPECT_EQ(l.channels[static_cast<std::size_t>(head.sixDofReference())].dof, 6);
    EXPECT_EQ(l.frame, "device_mm");
    for (const auto& ch : l.channels) EXPECT_EQ(ch.coil_axis, 2) << name << " " << ch.name;  // local z
  }
}

TEST(ShippedLayouts, EachBuildsTheFullPipelineWithTheDefaultRig) {
  LayoutDirEnv env;
  for (const char* name : kShipped) {
    const core::SensorLayout l = loadSensorLayout(name);
    PipelineOptions o;  // head frame, the demo rig, live palate
    StagePipeline p(l, o);
    EXPECT_NE(p.rig(), nullptr) << name;
    const auto stages = p.stageNames();
    EXPECT_EQ(stages, (std::vector<std::string>{"solve", "poses", "head", "rig", "palate", "targets"})) << name;
  }
}

TEST(LayoutFiles, AnUnknownNameListsTheKnownOnes) {
  LayoutDirEnv env;
  try {
    loadSensorLayout("wave-99");
    FAIL() << "no error";
  } catch (const UnknownLayoutError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown layout 'wave-99'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wave-16"), std::string::npos) << e.what();
  }
}

TEST(LayoutFiles, DofAndCoilAxisAreReadAndChecked) {
  const std::string base = R"({"channels":[{"name":"R","role":"ref_nose_bridge","rest_position_mm":[0,0,0],"rest_axis":[1,0,0])";
  const core::SensorLayout l = core::layoutFromJson(base + R"(,"dof":6,"coil_axis":"x"}]})", "mem");
  EXPECT_EQ(l.channels[0].dof, 6);
  EXPECT_EQ(l.channels[0].coil_axis, 0);
  EXPECT_EQ(core::layoutFromJson(core::layoutToJson(l), "again").channels[0].coil_axis, 0);
  for (const char* bad : {R"(,"dof":4}]})", R"(,"coil_axis":"w"}]})", R"(,"coil_axis":2}]})"}) {
    try {
      core::layoutFromJson(base + bad, "mem");
      FAIL() << bad;
    } catch (const core::LayoutError& e) {
      EXPECT_NE(std::string(e.what()).find("channels[0]."), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace emalive::server
