// The palate contour from a (simulated) palate trace, and its JSON.
#include "server/core/solve/palate_contour.hpp"

#include <gtest/gtest.h>

#include "server/core/sim/session_simulator.hpp"
#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/solve/head_tracker.hpp"
#include "server/core/solve/palate_json.hpp"

namespace emalive::core {
namespace {

struct Traced {
  PalateContour contour;
  PalateShape shape;
};

Traced traceSweep(double seconds, PalateOptions options = {}) {
  SimOptions o;
  o.seed = 12;
  o.noise_digits = 0;
  o.kind = SweepKind::PalateTrace;
  SessionSimulator sim(mngu0Layout(), o);
  const HeadTracker tracker(*headFrameFromLayout(mngu0Layout()));
  PalateTraceAccumulator acc(options);
  for (int i = 0; i < seconds * 200; ++i) {
    const SimSample& s = sim.next();
    acc.add(HeadTracker::toHead(tracker.fit(s.poses), s.poses[sim.traceChannel()]).pos_mm);
  }
  std::string why;
  auto c = acc.finish(&why);
  EXPECT_TRUE(c) << why;
  return {*c, sim.vocalTract().palate()};
}

TEST(PalateContour, FollowsTheSimulatedPalate) {
  const Traced t = traceSweep(30);
  const auto& pts = t.contour.points_mm;
  ASSERT_GT(pts.size(), 40u);
  // The traced range: the sensor went from 4 to 52 mm behind the incisor coil.
  EXPECT_NEAR(t.contour.x_max_mm, t.shape.anchor_mm.x() - PalateShape::kStart_mm, 1.0);
  EXPECT_NEAR(t.contour.x_min_mm, t.shape.anchor_mm.x() - PalateShape::kEnd_mm, 1.0);
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    // Away from the ends (where the smoothing kernel is one-sided and a local line may
    // extrapolate) within 0.15 mm of the palate, and within the +-1.2 mm lateral wobble.
    if (pts[i].x() < t.contour.x_max_mm - 3 && pts[i].x() > t.contour.x_min_mm + 3) {
      worst = std::max(worst, std::abs(pts[i].z() - t.shape.zAtX(pts[i].x())));
      EXPECT_LT(std::abs(pts[i].y()), 1.2);
    }
    if (i > 0) {
      EXPECT_GT(pts[i - 1].x(), pts[i].x()) << "anterior to posterior";
    }
  }
  EXPECT_LT(worst, 0.15);
  RecordProperty("worst_palate_error_mm", std::to_string(worst));
}

TEST(PalateContour, IsResampledAtTheRequestedSpacing) {
  PalateOptions o;
  o.spacing_mm = 2.0;
  const Traced t = traceSweep(15, o);
  const auto& pts = t.contour.points_mm;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) EXPECT_NEAR((pts[i] - pts[i - 1]).norm(), 2.0, 0.05);
  EXPECT_LE((pts.back() - pts[pts.size() - 2]).norm(), 2.0 + 1e-9);
}

TEST(PalateContour, RejectsATraceThatDoesNotMoveAlongThePalate) {
  PalateTraceAccumulator acc;
  for (int i = 0; i < 100; ++i) acc.add(Eigen::Vector3d(-20.2, 0, 10));
  acc.add(Eigen::Vector3d::Constant(std::nan("")));
  std::string why;
  EXPECT_FALSE(acc.finish(&why));
  EXPECT_NE(why.find("fewer than 3 bins"), std::string::npos);
}

TEST(PalateJson, RoundTripsTheContour) {
  PalateFile f;
  f.contour = traceSweep(8).contour;
  f.sensor = 1;
  f.source = "x.pos";
  f.head_frame = "reference_rule";
  const PalateFile g = palateFromJson(palateToJson(f), "mem");
  ASSERT_EQ(g.contour.points_mm.size(), f.contour.points_mm.size());
  for (std::size_t i = 0; i < f.contour.points_mm.size(); ++i)
    EXPECT_LT((g.contour.points_mm[i] - f.contour.points_mm[i]).norm(), 1e-12);
  EXPECT_EQ(g.sensor, 1);
  try {
    palateFromJson(R"({"format":"emalive-palate","points_mm":[[1,2,3],[1,2]]})", "p.json");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_NE(std::string(e.what()).find("p.json: points_mm[1]"), std::string::npos);
  }
  // The channel is an index 0..23 (the fuzzer's 1.4e12 was undefined behaviour as an int).
  for (const char* sensor : {"1.4e12", "-1", "24", "2.5"}) {
    try {
      palateFromJson(std::string(R"({"format":"emalive-palate","sensor":)") + sensor + R"(,"points_mm":[[1,2,3],[1,2,4]]})",
                     "p.json");
      FAIL() << sensor;
    } catch (const LayoutError& e) {
      EXPECT_NE(std::string(e.what()).find("p.json: sensor"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace emalive::core
