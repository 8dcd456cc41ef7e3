// SolverProcessor's head correction: the head frame comes from the first frame with every
// reference coil solved (or from a given HEADFRAME), and the upper-incisor reference, the head
// frame's origin, then stays at the origin while the simulated head drifts.
#include "server/daemon/solver_processor.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/head_frame.hpp"

namespace emalive::server {
namespace {

core::SensorLayout mngu0() { return *core::builtinLayout("mngu0"); }

int channelOf(const core::SensorLayout& layout, core::SensorRole role) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (layout.channels[c].role == role) return c;
  return -1;
}

protocol::AmpFrame toFrame(const core::SimSample& s) {
  protocol::AmpFrame f;
  f.seq = s.index;
  for (int i = 0; i < protocol::kAg500ValuesPerFrame; ++i) f.amp[i] = static_cast<float>(s.amp[i]);
  return f;
}

struct RunResult {
  double worst_from_origin_mm = 0;  // upper-incisor coil, head frame, largest distance from 0
  double drift_mm = 0;              // the same coil's largest Autokal motion from its start
};

// Runs `frames` simulated frames (strong head drift) through the processor.
RunResult run(SolverProcessor& proc, int frames) {
  const core::SensorLayout layout = mngu0();
  const int ui = channelOf(layout, core::SensorRole::RefUpperIncisor);
  EXPECT_GE(ui, 0);
  core::SimOptions so;
  so.seed = 11;
  so.head_drift_scale = 3.0;
  core::SessionSimulator sim(layout, so);
  ProcessedFrame out;
  RunResult r;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  for (int k = 0; k < frames; ++k) {
    const core::SimSample& s = sim.next();
    if (k == 0) start = s.poses[ui].pos_mm;
    r.drift_mm = std::max(r.drift_mm, (s.poses[ui].pos_mm - start).norm());
    proc.process(toFrame(s), out);
    const auto& w = out.coils[ui];
    EXPECT_EQ(w.status, protocol::CoilStatus::Ok) << "frame " << k;
    r.worst_from_origin_mm = std::max(r.worst_from_origin_mm, Eigen::Vector3d(w.pos_mm[0], w.pos_mm[1], w.pos_mm[2]).norm());
  }
  return r;
}

// The layout's nominal reference positions are not the speaker's: here the upper-incisor coil
// sits 4 mm from where the layout says. The frame must come from the measured coils.
TEST(SolverProcessor, TakesTheHeadFrameFromTheFirstSolvedFrame) {
  SolverProcessorOptions o;
  o.rig = false;
  core::SensorLayout nominal = mngu0();
  nominal.channels[channelOf(nominal, core::SensorRole::RefUpperIncisor)].rest_pos_mm += Eigen::Vector3d(3, 0, 2.6);
  SolverProcessor proc(nominal, o);
  const RunResult r = run(proc, 2000);
  EXPECT_GT(r.drift_mm, 1.0) << "the simulated head should drift";
  EXPECT_LT(r.worst_from_origin_mm, 0.5) << "the upper incisor is the head frame's origin";
}

TEST(SolverProcessor, UsesAGivenHeadFrame) {
  SolverProcessorOptions o;
  o.rig = false;
  o.given_head_frame = core::headFrameFromLayout(mngu0());
  ASSERT_TRUE(o.given_head_frame.has_value());
  SolverProcessor proc(mngu0(), o);
  EXPECT_LT(run(proc, 400).worst_from_origin_mm, 0.5);
}

}  // namespace
}  // namespace emalive::server
