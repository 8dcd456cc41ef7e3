// server/daemon/stages/targets_stage: sensors found by name or role, refused sets, recorded
// path targets read from a position file, and the messages a frame carries.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "protocol/formats/pos_stream.hpp"
#include "server/core/targets/target_set_json.hpp"
#include "server/daemon/stages/targets_stage.hpp"
#include "tests/test_support.hpp"

using namespace emalive;
using server::TargetsStage;

namespace {

core::SensorLayout mngu0() { return *core::builtinLayout("mngu0"); }

server::PipelineFrame frameWithT1(const protocol::Frame& input, const Eigen::Vector3d& t1) {
  server::PipelineFrame f;
  f.input = &input;
  f.poses.resize(12);
  f.poses[0].pos_mm = t1;
  f.poses[0].status = protocol::CoilStatus::Ok;
  return f;
}

std::string errorOf(TargetsStage& stage, const std::string& text) {
  try {
    stage.setTargets(core::targetSetFromJson(text, "t"));
  } catch (const core::TargetSetError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TargetsStage, FindsSensorsByNameOrRoleAndRefusesOthers) {
  TargetsStage stage(mngu0(), nullptr);
  EXPECT_EQ(errorOf(stage, R"({"targets":[{"name":"a","sensor":"T1","center_mm":[0,0,0]},
                               {"name":"b","sensor":"tongue_dorsum","center_mm":[0,0,0]}]})"), "");
  EXPECT_NE(errorOf(stage, R"({"targets":[{"name":"a","sensor":"T9","center_mm":[0,0,0]}]})").find("targets[0].sensor"),
            std::string::npos);
  // A contour needs the rig's tongue.
  EXPECT_NE(errorOf(stage, R"({"targets":[{"name":"c","shape":"contour","points_mm":[[0,0],[1,1]]}]})").find("needs a rig"),
            std::string::npos);
}

TEST(TargetsStage, AFrameCarriesScoresAndEvents) {
  TargetsStage stage(mngu0(), nullptr);
  const std::string set_msg = stage.setTargets(core::targetSetFromJson(
      R"({"targets":[{"name":"a","sensor":"tongue_tip","center_mm":[10,0,0],"radius_mm":2,"outer_mm":4,"dwell_ms":0}]})", "t"));
  EXPECT_EQ(nlohmann::json::parse(set_msg)["set"]["targets"][0]["name"], "a");
  protocol::Frame input;
  input.seq = 41;
  input.t_device_s = 0.205;
  server::PipelineFrame f = frameWithT1(input, Eigen::Vector3d(13, 0, 0));  // 3 mm away: score 0.5
  stage.process(f);
  const auto m = nlohmann::json::parse(f.targets_message);
  EXPECT_EQ(m["type"], "targets");
  EXPECT_EQ(m["seq"], 41);
  EXPECT_EQ(m["state"], "none");
  EXPECT_DOUBLE_EQ(m["targets"][0]["distance_mm"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(m["targets"][0]["score"].get<double>(), 0.5);
  EXPECT_FALSE(m["targets"][0]["inside"].get<bool>());
  EXPECT_TRUE(f.target_events.empty());
  input.seq = 42;
  server::PipelineFrame g = frameWithT1(input, Eigen::Vector3d(11, 0, 0));
  stage.process(g);
  ASSERT_EQ(g.target_events.size(), 2u);  // enter and (dwell 0) hit
  const auto e = nlohmann::json::parse(g.target_events[1]);
  EXPECT_EQ(e["type"], "target_event");
  EXPECT_EQ(e["event"], "hit");
  EXPECT_EQ(e["target"], "a");
  EXPECT_EQ(e["seq"], 42);
  // A missing pose: distance null, score 0, and a leave.
  input.seq = 43;
  server::PipelineFrame h = frameWithT1(input, Eigen::Vector3d(11, 0, 0));
  h.poses[0].clear();
  stage.process(h);
  const auto n = nlohmann::json::parse(h.targets_message);
  EXPECT_TRUE(n["targets"][0]["distance_mm"].is_null());
  EXPECT_EQ(n["targets"][0]["score"], 0);
  ASSERT_EQ(h.target_events.size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(h.target_events[0])["event"], "leave");
  std::string why;
  EXPECT_FALSE(stage.control(server::TargetControl::Pause, why));
  EXPECT_NE(why.find("none"), std::string::npos);
}

TEST(TargetsStage, RecordedPathsFollowTheirPositionFile) {
  test::TempDir dir;
  // A 12-channel AG500 .pos at 200 Hz where channel 1 (T1) walks along x, 1 mm a sample.
  protocol::SweepHeader h;
  h.format = protocol::SweepFormat::Ag500Pos;
  h.channels = 12;
  h.transmitters = 0;
  h.rate_hz = 200;
  const std::string file = (dir / "model.pos").string();
  {
    protocol::PosStreamWriter w(file, h);
    std::vector<protocol::PosRecord> rec(12);
    for (int k = 0; k < 100; ++k) {
      for (auto& r : rec) r = {0, 0, 0, 0, 0, 0, 0};
      rec[0].x_mm = float(k);
      w.write(rec.data());
    }
    w.close();
  }
  TargetsStage stage(mngu0(), nullptr);
  core::TargetSet set = core::targetSetFromJson(
      R"({"targets":[{"name":"m","sensor":"T1","shape":"path","path":{"kind":"recording","file":"model.pos"}}]})", "t");
  EXPECT_THROW(stage.setTargets(set), core::TargetSetError);  // not loaded yet
  stage.loadTrajectories(set, dir.path().string());
  ASSERT_EQ(set.targets[0].trajectory->t_s.size(), 100u);
  stage.setTargets(set);
  protocol::Frame input;
  server::PipelineFrame f = frameWithT1(input, Eigen::Vector3d(0, 0, 0));
  for (int k = 0; k <= 20; ++k) {  // 0.1 s of device time: the centre at x = 20
    input.seq = static_cast<std::uint64_t>(k);
    input.t_device_s = k / 200.0;
    f.targets_message.clear();
    stage.process(f);
  }
  const auto m = nlohmann::json::parse(f.targets_message);
  EXPECT_NEAR(m["targets"][0]["centre_mm"][0].get<double>(), 20.0, 1e-6);
  // A missing file is an error.
  core::TargetSet bad = core::targetSetFromJson(
      R"({"targets":[{"name":"m","sensor":"T1","shape":"path","path":{"kind":"recording","file":"nosuch.pos"}}]})", "t");
  EXPECT_ANY_THROW(stage.loadTrajectories(bad, dir.path().string()));
}
