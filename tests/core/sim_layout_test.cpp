// Sensor layouts: built-in layouts, JSON round trip, the config/layouts files, and errors that
// name the offending key.
#include "server/core/sim/sensor_layout.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "server/core/sim/sensor_layout_json.hpp"
#include "tests/test_support.hpp"

namespace emalive::core {
namespace {

void expectSameLayout(const SensorLayout& a, const SensorLayout& b, double tol) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.channelCount(), b.channelCount());
  for (int c = 0; c < a.channelCount(); ++c) {
    EXPECT_EQ(a.channels[c].name, b.channels[c].name) << "channel " << c + 1;
    EXPECT_EQ(a.channels[c].role, b.channels[c].role) << "channel " << c + 1;
    EXPECT_LE((a.channels[c].rest_pos_mm - b.channels[c].rest_pos_mm).norm(), tol) << "channel " << c + 1;
    EXPECT_LE((a.channels[c].rest_axis - b.channels[c].rest_axis).norm(), tol) << "channel " << c + 1;
  }
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string errorOf(const std::string& text) {
  try {
    layoutFromJson(text, "x.json");
  } catch (const LayoutError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SensorLayout, Mngu0HasTwelveChannelsWithFourReferences) {
  const SensorLayout l = mngu0Layout();
  ASSERT_EQ(l.channelCount(), 12);
  EXPECT_EQ(l.referenceChannels().size(), 4u);
  for (SensorRole r : {SensorRole::TongueTip, SensorRole::TongueBlade, SensorRole::TongueDorsum, SensorRole::Jaw,
                       SensorRole::UpperLip, SensorRole::LowerLip, SensorRole::RefLeftEar, SensorRole::RefRightEar,
                       SensorRole::RefNoseBridge, SensorRole::RefUpperIncisor})
    EXPECT_GE(l.findRole(r), 0) << roleName(r);
  for (const auto& c : l.channels) {
    EXPECT_LE(c.rest_pos_mm.norm(), 110.0) << c.name;
    EXPECT_NEAR(c.rest_axis.norm(), 1.0, 1e-12) << c.name;
  }
  // Anatomy in the documented convention (x forward, y left, z up).
  const auto& ch = l.channels;
  EXPECT_GT(ch[l.findRole(SensorRole::RefLeftEar)].rest_pos_mm.y(), 50);
  EXPECT_LT(ch[l.findRole(SensorRole::RefRightEar)].rest_pos_mm.y(), -50);
  EXPECT_GT(ch[l.findRole(SensorRole::TongueTip)].rest_pos_mm.x(), ch[l.findRole(SensorRole::TongueDorsum)].rest_pos_mm.x());
  EXPECT_GT(ch[l.findRole(SensorRole::RefNoseBridge)].rest_pos_mm.z(), ch[l.findRole(SensorRole::UpperLip)].rest_pos_mm.z());
}

TEST(SensorLayout, Ag501GreekUsesTheGlassesAsTheOnlyReferences) {
  const SensorLayout l = ag501GreekLayout();
  ASSERT_EQ(l.channelCount(), 12);
  EXPECT_EQ(l.referenceChannels(), (std::vector<int>{0, 1}));
  EXPECT_EQ(l.channels[2].name, "TB");
  EXPECT_EQ(l.channels[4].role, SensorRole::TongueTip);
}

TEST(SensorLayoutJson, RoundTripsTheBuiltInLayoutsExactly) {
  for (const SensorLayout& l : {mngu0Layout(), ag501GreekLayout()}) {
    const SensorLayout back = layoutFromJson(layoutToJson(l), "mem");
    expectSameLayout(l, back, 0.0);
    EXPECT_EQ(back.description, l.description);
  }
}

TEST(SensorLayoutJson, ConfigFilesMatchTheEmbeddedLayouts) {
  for (const char* name : {"mngu0", "ag501-greek"}) {
    const auto path = test::sourceDir() / "config/layouts" / (std::string(name) + ".json");
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    expectSameLayout(layoutFromJson(readText(path), path.string()), *builtinLayout(name), 1e-9);
  }
}

TEST(SensorLayoutJson, AcceptsAnglesInsteadOfAnAxis) {
  const SensorLayout l = layoutFromJson(
      R"({"channels":[{"name":"a","role":"jaw","rest_position_mm":[1,2,3],"rest_angles_deg":[90,0]}]})", "m");
  ASSERT_EQ(l.channelCount(), 1);
  EXPECT_NEAR((l.channels[0].rest_axis - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

TEST(SensorLayoutJson, ErrorsNameTheFileAndTheKey) {
  const std::string ok = R"({"name":"a","role":"jaw","rest_position_mm":[1,2,3],"rest_axis":[0,0,1]})";
  EXPECT_NE(errorOf("{\"channels\": [" + ok + ", {\"name\":\"b\",\"role\":\"nose\",\"rest_position_mm\":[1,2,3],\"rest_axis\":[0,0,1]}]}")
                .find("x.json: channels[1].role: expected one of tongue_tip"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"channels":[{"name":"a","role":"jaw","rest_axis":[0,0,1]}]})").find("channels[0].rest_position_mm"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"channels":[{"name":"a","role":"jaw","rest_position_mm":[1,"2",3],"rest_axis":[0,0,1]}]})")
                .find("channels[0].rest_position_mm[1]: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"channels":[{"name":"a","role":"jaw","rest_position_mm":[1,2,3],"rest_axis":[0,0,0]}]})")
                .find("channels[0].rest_axis: expected a non-zero vector"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"channels":[{"channel":2,"name":"a","role":"jaw","rest_position_mm":[1,2,3],"rest_axis":[0,0,1]}]})")
                .find("channels[0].channel"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"channels":[]})").find("channels: expected a non-empty array"), std::string::npos);
  EXPECT_NE(errorOf(R"({"format":"other","channels":[)" + ok + "]}").find("format: expected"), std::string::npos);
  EXPECT_NE(errorOf("{not json").find("x.json: (document): expected JSON"), std::string::npos);
  // nlohmann reports a number too large for a double as out_of_range, not parse_error (found by
  // fuzzing): still a LayoutError.
  EXPECT_NE(errorOf(R"({"channels":[{"rest_position_mm":[1e99999,0,0]}]})").find("x.json: (document)"), std::string::npos);
}

}  // namespace
}  // namespace emalive::core
