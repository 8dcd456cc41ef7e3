// server/core/targets: scoring, hit/dwell logic, sequences and the target-set JSON, on exact
// synthetic trajectories (docs/biofeedback.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "server/core/targets/midsagittal_section.hpp"
#include "server/core/targets/target_scorer.hpp"
#include "server/core/targets/target_set_json.hpp"

using namespace emalive::core;
using Eigen::Vector3d;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRate = 200.0;

TargetSet oneSphere(double dwell_ms = 200) {
  return targetSetFromJson(R"({"targets":[{"name":"alveolar","sensor":"T1","shape":"sphere","center_mm":[10,0,0],
    "radius_mm":3,"outer_mm":8,"dwell_ms":)" + std::to_string(dwell_ms) + "}]}",
                           "test");
}

// Runs positions x(t) (one target's sensor on the x axis, y = z = 0) through a scorer at 200 Hz.
struct Trace {
  std::vector<TargetEvent> events;
  std::vector<std::vector<TargetReading>> readings;
};

template <typename X>
Trace run(TargetScorer& s, int frames, X x, std::uint64_t first_seq = 0) {
  Trace r;
  for (int k = 0; k < frames; ++k) {
    std::vector<Vector3d> pos(s.set().targets.size(), Vector3d(x(k), 0, 0));
    TargetFrameInput in;
    in.seq = first_seq + static_cast<std::uint64_t>(k);
    in.t_device_s = k / kRate;
    in.sensor_mm = &pos;
    std::vector<TargetReading> read;
    s.update(in, read, r.events);
    r.readings.push_back(read);
  }
  return r;
}

std::vector<std::string> kinds(const Trace& r) {
  std::vector<std::string> out;
  for (const auto& e : r.events) out.push_back(toString(e.kind));
  return out;
}

}  // namespace

TEST(TargetScore, IsOneInsideLinearToOuterAndZeroForNaN) {
  EXPECT_EQ(targetScore(0, 3, 8), 1.0);
  EXPECT_EQ(targetScore(3, 3, 8), 1.0);
  EXPECT_DOUBLE_EQ(targetScore(5.5, 3, 8), 0.5);
  EXPECT_EQ(targetScore(8, 3, 8), 0.0);
  EXPECT_EQ(targetScore(100, 3, 8), 0.0);
  EXPECT_EQ(targetScore(kNaN, 3, 8), 0.0);
  EXPECT_EQ(targetScore(3.5, 3, 3), 0.0);  // outer = radius: a step
}

TEST(TargetScorer, EnteringAndStayingHitsOnceAfterTheDwell) {
  TargetScorer s(oneSphere(200));
  // Outside (x = 0, 10 mm away) for 100 frames, then at the centre.
  const Trace r = run(s, 300, [](int k) { return k < 100 ? 0.0 : 10.0; });
  ASSERT_EQ(kinds(r), (std::vector<std::string>{"enter", "hit"}));
  EXPECT_EQ(r.events[0].seq, 100u);
  EXPECT_EQ(r.events[1].seq, 140u);  // 200 ms at 200 Hz after the enter
  EXPECT_DOUBLE_EQ(r.events[1].t_device_s, 140 / kRate);
  EXPECT_DOUBLE_EQ(r.readings[50][0].distance_mm, 10.0);
  EXPECT_EQ(r.readings[50][0].score, 0.0);
  EXPECT_FALSE(r.readings[50][0].inside);
  EXPECT_EQ(r.readings[200][0].score, 1.0);
  EXPECT_TRUE(r.readings[200][0].inside);
  EXPECT_TRUE(r.readings[200][0].active);
}

TEST(TargetScorer, GrazingTheOuterRadiusScoresButNeverEnters) {
  TargetScorer s(oneSphere());
  // 7.9 mm from the centre: within outer_mm (8), outside radius_mm (3).
  const Trace r = run(s, 200, [](int) { return 10.0 - 7.9; });
  EXPECT_TRUE(r.events.empty());
  EXPECT_NEAR(r.readings[10][0].score, (8 - 7.9) / 5.0, 1e-12);
  EXPECT_FALSE(r.readings[10][0].inside);
}

TEST(TargetScorer, LeavingBeforeTheDwellIsNoHit) {
  // Inside for 39 frames (195 ms < 200 ms), out; in again for 41 frames: one hit, on the second entry.
  TargetScorer s(oneSphere(200));
  const Trace r = run(s, 200, [](int k) { return (k >= 10 && k < 49) || (k >= 100 && k < 141) ? 10.0 : 0.0; });
  ASSERT_EQ(kinds(r), (std::vector<std::string>{"enter", "leave", "enter", "hit", "leave"}));
  EXPECT_EQ(r.events[1].seq, 49u);
  EXPECT_EQ(r.events[3].seq, 140u);
  EXPECT_EQ(r.events[4].seq, 141u);
}

TEST(TargetScorer, MissingSamplesNeverHitAndEndAnEntry) {
  TargetScorer s(oneSphere(100));
  // At the centre but every 10th sample missing: no 20 consecutive inside frames (100 ms), no hit.
  const Trace r = run(s, 400, [](int k) { return k % 10 == 9 ? kNaN : 10.0; });
  for (const auto& e : r.events) EXPECT_NE(e.kind, TargetEventKind::Hit);
  EXPECT_TRUE(std::isnan(r.readings[9][0].distance_mm));
  EXPECT_EQ(r.readings[9][0].score, 0.0);
  EXPECT_FALSE(r.readings[9][0].inside);
  // All missing: nothing at all.
  TargetScorer s2(oneSphere(0));
  EXPECT_TRUE(run(s2, 100, [](int) { return kNaN; }).events.empty());
}

TEST(TargetScorer, ZeroDwellHitsOnTheEnteringFrame) {
  TargetScorer s(oneSphere(0));
  const Trace r = run(s, 20, [](int k) { return k >= 5 ? 9.0 : 0.0; });
  ASSERT_EQ(kinds(r), (std::vector<std::string>{"enter", "hit"}));
  EXPECT_EQ(r.events[0].seq, 5u);
  EXPECT_EQ(r.events[1].seq, 5u);
}

TEST(TargetScorer, OscillatingPathMovesItsCentre) {
  TargetScorer s(targetSetFromJson(R"({"targets":[{"name":"osc","sensor":"T2","shape":"path",
    "path":{"kind":"oscillate","from_mm":[0,0,0],"to_mm":[20,0,0],"frequency_hz":1},"radius_mm":2}]})", "t"));
  const Trace r = run(s, 201, [](int) { return 10.0; });
  EXPECT_NEAR(r.readings[0][0].centre_mm.x(), 0.0, 1e-9);
  EXPECT_NEAR(r.readings[50][0].centre_mm.x(), 10.0, 1e-9);   // a quarter period
  EXPECT_NEAR(r.readings[100][0].centre_mm.x(), 20.0, 1e-9);  // half
  EXPECT_NEAR(r.readings[100][0].distance_mm, 10.0, 1e-9);
  EXPECT_TRUE(r.readings[50][0].inside);
}

TEST(TargetScorer, RecordedTrajectoryIsInterpolatedAndLooped) {
  Target t;
  t.shape = TargetShape::Path;
  TrajectoryPath p;
  p.t_s = {0, 1, 2};
  p.centre_mm = {Vector3d(0, 0, 0), Vector3d(10, 0, 0), Vector3d(10, 10, 0)};
  t.trajectory = p;
  EXPECT_TRUE(targetCentre(t, 0.5).isApprox(Vector3d(5, 0, 0)));
  EXPECT_TRUE(targetCentre(t, 1.5).isApprox(Vector3d(10, 5, 0)));
  EXPECT_TRUE(targetCentre(t, 2.5).isApprox(Vector3d(5, 0, 0)));  // looped
  t.trajectory->loop = false;
  EXPECT_TRUE(targetCentre(t, 9).isApprox(Vector3d(10, 10, 0)));
}

TEST(TargetScorer, SequenceRunsTrialsWithTimeoutsHitsAndRests) {
  TargetSet set = targetSetFromJson(R"({"targets":[
      {"name":"t","sensor":"T1","center_mm":[10,0,0],"radius_mm":3,"dwell_ms":100},
      {"name":"k","sensor":"T1","center_mm":[-10,0,0],"radius_mm":3,"dwell_ms":100}],
    "sequence":{"order":["t","k"],"trials":2,"trial_s":1,"rest_s":0.5}})", "seq");
  TargetScorer s(set);
  EXPECT_EQ(s.state(), SequenceState::Ready);
  EXPECT_EQ(s.trialCount(), 4);
  // Before start nothing is active and nothing happens.
  Trace r = run(s, 10, [](int) { return 10.0; });
  EXPECT_TRUE(r.events.empty());
  EXPECT_FALSE(r.readings[5][0].active);
  ASSERT_TRUE(s.start());
  // The sensor sits on t's centre: t's trials hit after the dwell, k's time out.
  r = run(s, 1200, [](int) { return 10.0; }, 1000);
  std::vector<std::string> want = {"trial_start", "enter", "hit", "trial_end",  // t, trial 1: hit at 100 ms
                                   "trial_start", "trial_end",                    // k, trial 2: 1 s, no hit
                                   "trial_start", "enter", "hit", "trial_end",  // t, trial 3
                                   "trial_start", "trial_end", "sequence_end"};  // k, trial 4
  ASSERT_EQ(kinds(r), want);
  const TargetEvent& first_end = r.events[3];
  EXPECT_EQ(first_end.trial, 1);
  EXPECT_EQ(first_end.target, 0);
  EXPECT_TRUE(first_end.hit);
  EXPECT_NEAR(first_end.time_to_hit_s, 0.1, 1e-9);
  EXPECT_EQ(first_end.peak_score, 1.0);
  EXPECT_EQ(first_end.mean_score, 1.0);
  EXPECT_EQ(first_end.seq, 1020u);  // start frame 1000 + 20 frames
  const TargetEvent& k_start = r.events[4];
  EXPECT_EQ(k_start.seq, 1020u + 100u);  // after 0.5 s of rest
  const TargetEvent& k_end = r.events[5];
  EXPECT_FALSE(k_end.hit);
  EXPECT_TRUE(std::isnan(k_end.time_to_hit_s));
  EXPECT_EQ(k_end.seq, k_start.seq + 200u);  // the 1 s limit
  EXPECT_EQ(k_end.peak_score, 0.0);           // 20 mm from k's centre
  EXPECT_EQ(s.state(), SequenceState::Done);
}

TEST(TargetScorer, PauseStopsTheClockAndStopEndsTheTrial) {
  TargetSet set = targetSetFromJson(R"({"targets":[{"name":"t","sensor":"T1","center_mm":[10,0,0],"dwell_ms":100}],
    "sequence":{"order":["t"],"trials":3,"trial_s":1,"rest_s":0}})", "seq");
  TargetScorer s(set);
  EXPECT_FALSE(s.pause());
  ASSERT_TRUE(s.start());
  Trace r = run(s, 100, [](int) { return 0.0; });  // 0.5 s outside
  ASSERT_TRUE(s.pause());
  EXPECT_EQ(s.state(), SequenceState::Paused);
  r = run(s, 400, [](int) { return 10.0; }, 100);  // 2 s paused at the centre: nothing counts
  EXPECT_TRUE(r.events.empty());
  ASSERT_TRUE(s.resume());
  r = run(s, 10, [](int) { return 0.0; }, 500);
  EXPECT_TRUE(r.events.empty());  // the trial's clock is at 0.55 s of 1 s
  ASSERT_TRUE(s.stop());
  r = run(s, 10, [](int) { return 0.0; }, 510);
  ASSERT_EQ(kinds(r), (std::vector<std::string>{"trial_end"}));
  EXPECT_TRUE(r.events[0].stopped);
  EXPECT_EQ(s.state(), SequenceState::Ready);
  EXPECT_FALSE(s.resume());
}

TEST(MidsagittalSection, CutsTrianglesAndMeasuresContours) {
  // One triangle crossing y = 0: vertices at y = -1, +1, +1.
  const float p[] = {0, -1, 0, 2, 1, 0, 0, 1, 2};
  Eigen::Matrix3Xi tri(3, 1);
  tri << 0, 1, 2;
  const auto segs = midsagittalSection(p, 3, tri);
  ASSERT_EQ(segs.size(), 1u);
  // Crossings at the midpoints of the two edges from vertex 0.
  const Eigen::Vector4d s = segs[0];
  EXPECT_TRUE((s - Eigen::Vector4d(1, 0, 0, 1)).norm() < 1e-6 || (s - Eigen::Vector4d(0, 1, 1, 0)).norm() < 1e-6) << s.transpose();
  // A target contour along z = 3: the cut's endpoints (1, 0) and (0, 1) are 3 and 2 mm from it.
  const std::vector<Eigen::Vector4d> target = {Eigen::Vector4d(-10, 3, 10, 3)};
  const ContourDistance d = contourDistance(segs, target);
  EXPECT_NEAR(d.mean_mm, 2.5, 1e-6);
  EXPECT_NEAR(d.max_mm, 3.0, 1e-6);
  EXPECT_TRUE(std::isnan(contourDistance({}, target).mean_mm));
}

TEST(TargetSetJson, ErrorsNameTheField) {
  auto error = [](const std::string& text) {
    try {
      targetSetFromJson(text, "set.json");
    } catch (const TargetSetError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("{").find("valid JSON"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[]})").find("targets"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2]}]})").find("targets[0].center_mm"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3],"radius_mm":-1}]})").find("targets[0].radius_mm"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3],"radius_mm":5,"outer_mm":4}]})").find("targets[0].outer_mm"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","center_mm":[1,2,3]}]})").find("targets[0].sensor"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","shape":"cube"}]})").find("targets[0].shape"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3],"colour":"red"}]})").find("targets[0].colour"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3]},{"name":"a","sensor":"T2","center_mm":[1,2,3]}]})").find("targets[1].name"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","shape":"path","path":{"kind":"spiral"}}]})").find("targets[0].path.kind"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"c","shape":"contour","points_mm":[[1,2]]}]})").find("targets[0].points_mm"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3]}],"sequence":{"order":["b"]}})").find("sequence.order[0]"), std::string::npos);
  EXPECT_NE(error(R"({"targets":[{"name":"a","sensor":"T1","center_mm":[1,2,3]}],"sequence":{"order":["a"],"trials":2.5}})").find("sequence.trials"), std::string::npos);
}

TEST(TargetSetJson, RoundTrips) {
  const std::string text = R"({"targets":[
    {"name":"s","sensor":"T1","shape":"sphere","center_mm":[1,2,3],"radius_mm":2,"outer_mm":6,"dwell_ms":150},
    {"name":"o","sensor":"tongue_tip","shape":"path","path":{"kind":"oscillate","from_mm":[0,0,0],"to_mm":[1,1,1],"frequency_hz":0.25}},
    {"name":"r","sensor":"T2","shape":"path","path":{"kind":"recording","file":"model.pos","loop":false}},
    {"name":"c","shape":"contour","points_mm":[[0,0],[5,1],[10,0]],"radius_mm":1.5}],
    "sequence":{"order":["s","o"],"trials":3,"trial_s":4,"rest_s":1,"interleave":false}})";
  const TargetSet a = targetSetFromJson(text, "t");
  ASSERT_EQ(a.targets.size(), 4u);
  EXPECT_EQ(a.targets[2].trajectory->file_sensor, "T2");  // the target's sensor by default
  EXPECT_EQ(a.targets[3].contour_segments_mm.size(), 2u);
  const std::string once = targetSetToJson(a);
  EXPECT_EQ(targetSetToJson(targetSetFromJson(once, "again")), once);
}
