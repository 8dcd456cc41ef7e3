// The stage pipeline: its stage list follows the configuration; solve runs on amplitude frames
// only and never on an AG501's; device poses pass straight on (axes from quaternions by the
// layout's coil_axis); head correction takes the head frame from the first frame with the
// reference coils (or a given HEADFRAME, or a 6-DOF reference's own frame) and the upper-incisor
// reference, the head frame's origin, then stays at the origin while the simulated head drifts.
#include "server/daemon/stages/stage_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/head_frame.hpp"
#include "protocol/pose_angles.hpp"

namespace emalive::server {
namespace {

core::SensorLayout mngu0() { return *core::builtinLayout("mngu0"); }

int channelOf(const core::SensorLayout& layout, core::SensorRole role) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (layout.channels[c].role == role) return c;
  return -1;
}

protocol::Frame toFrame(const core::SimSample& s) {
  protocol::Frame f;
  f.seq = s.index;
  for (int i = 0; i < protocol::kAg500ValuesPerFrame; ++i) f.amp[i] = static_cast<float>(s.amp[i]);
  return f;
}

struct RunResult {
  double worst_from_origin_mm = 0;  // upper-incisor coil, head frame, largest distance from 0
  double drift_mm = 0;              // the same coil's largest Autokal motion from its start
};

// Runs `frames` simulated frames (strong head drift) through the processor.
RunResult run(StagePipeline& proc, int frames) {
  const core::SensorLayout layout = mngu0();
  const int ui = channelOf(layout, core::SensorRole::RefUpperIncisor);
  EXPECT_GE(ui, 0);
  core::SimOptions so;
  so.seed = 11;
  so.head_drift_scale = 3.0;
  core::SessionSimulator sim(layout, so);
  PipelineFrame out;
  RunResult r;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  for (int k = 0; k < frames; ++k) {
    const core::SimSample& s = sim.next();
    if (k == 0) start = s.poses[ui].pos_mm;
    r.drift_mm = std::max(r.drift_mm, (s.poses[ui].pos_mm - start).norm());
    proc.process(toFrame(s), out);
    const PipelinePose& w = out.poses[static_cast<std::size_t>(ui)];
    EXPECT_EQ(w.status, protocol::CoilStatus::Ok) << "frame " << k;
    r.worst_from_origin_mm = std::max(r.worst_from_origin_mm, w.pos_mm.norm());
  }
  return r;
}

// The layout's nominal reference positions are not the speaker's: here the upper-incisor coil
// sits 4 mm from where the layout says. The frame must come from the measured coils.
TEST(StagePipeline, TakesTheHeadFrameFromTheFirstSolvedFrame) {
  PipelineOptions o;
  o.rig = false;
  core::SensorLayout nominal = mngu0();
  nominal.channels[channelOf(nominal, core::SensorRole::RefUpperIncisor)].rest_pos_mm += Eigen::Vector3d(3, 0, 2.6);
  StagePipeline proc(nominal, o);
  const RunResult r = run(proc, 2000);
  EXPECT_GT(r.drift_mm, 1.0) << "the simulated head should drift";
  EXPECT_LT(r.worst_from_origin_mm, 0.5) << "the upper incisor is the head frame's origin";
}

TEST(StagePipeline, UsesAGivenHeadFrame) {
  PipelineOptions o;
  o.rig = false;
  o.given_head_frame = core::headFrameFromLayout(mngu0());
  ASSERT_TRUE(o.given_head_frame.has_value());
  StagePipeline proc(mngu0(), o);
  EXPECT_LT(run(proc, 400).worst_from_origin_mm, 0.5);
}


// ---- pose frames, stage list -----------------------------------------------------------------

// A layout of n sensors: channel 0 a 6-DOF reference, the rest tongue coils and a jaw.
core::SensorLayout sixDofLayout() {
  core::SensorLayout l;
  l.name = "test-6dof";
  auto add = [&](const char* name, core::SensorRole role, int dof) {
    core::SensorSpec s;
    s.name = name;
    s.role = role;
    s.dof = dof;
    l.channels.push_back(s);
  };
  add("REF", core::SensorRole::RefNoseBridge, 6);
  add("TT", core::SensorRole::TongueTip, 5);
  add("TB", core::SensorRole::TongueBlade, 5);
  add("JAW", core::SensorRole::Jaw, 5);
  return l;
}

void setPose(protocol::Frame& f, int c, const Eigen::Vector3d& p, const Eigen::Quaterniond* q, const Eigen::Vector3d& axis) {
  protocol::DevicePose& d = f.poses[static_cast<std::size_t>(c)];
  double phi = 0, theta = 0;
  protocol::anglesFromAxis({axis.x(), axis.y(), axis.z()}, phi, theta);
  d.record = {float(p.x()), float(p.y()), float(p.z()), float(phi), float(theta), 0.25f, 0.0f};
  d.has_rotation = q != nullptr;
  if (q) d.q_wxyz = {float(q->w()), float(q->x()), float(q->y()), float(q->z())};
  f.valid_mask |= 1u << c;
}

TEST(StagePipeline, TheStageListFollowsTheConfiguration) {
  PipelineOptions o;
  o.rig = false;
  EXPECT_EQ(StagePipeline(mngu0(), o).stageNames(), (std::vector<std::string>{"solve", "poses", "head", "palate", "targets"}));
  o.head_frame = false;
  o.solve = false;
  EXPECT_EQ(StagePipeline(mngu0(), o).stageNames(), (std::vector<std::string>{"poses", "targets"}));
  o.head_frame = true;
  o.rig = true;
  o.live_palate = false;
  StagePipeline p(mngu0(), o);
  EXPECT_EQ(p.stageNames(), (std::vector<std::string>{"poses", "head", "rig", "targets"}));
  const auto lat = p.stageLatencies();
  ASSERT_EQ(lat.size(), 4u);
  EXPECT_EQ(lat[1].stage, "head");
}

TEST(StagePipeline, AnAg501sAmplitudesAreNeverFedToTheAg500Solver) {
  PipelineOptions o;
  o.rig = false;
  o.head_frame = false;
  StagePipeline p(mngu0(), o);
  protocol::Frame f;
  f.sensors = 16;
  f.transmitters = 9;
  f.valid_mask = 0xFFFF;
  for (int i = 0; i < 16 * 9; ++i) f.amp[static_cast<std::size_t>(i)] = 0.1f * float(i % 7);
  PipelineFrame out;
  p.process(f, out);
  ASSERT_EQ(out.poses.size(), 12u);
  for (const PipelinePose& pose : out.poses) EXPECT_EQ(pose.status, protocol::CoilStatus::Missing);
  EXPECT_EQ(p.stageLatencies()[0].stats->count(), 1u);  // solve ran (and refused), poses did not
  EXPECT_EQ(p.stageLatencies()[1].stats->count(), 0u);
}

TEST(StagePipeline, DevicePosesPassStraightOnAndRotationsGiveTheLayoutsCoilAxis) {
  core::SensorLayout l = sixDofLayout();
  l.channels[2].coil_axis = 0;  // TB's coil along its local x
  PipelineOptions o;
  o.rig = false;
  o.head_frame = false;
  o.solve = false;
  StagePipeline p(l, o);
  protocol::Frame f = protocol::Frame::posesFrame(4);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  setPose(f, 1, {10, 20, 30}, nullptr, Eigen::Vector3d(0.6, 0.0, 0.8));
  setPose(f, 2, {-5, 4, 3}, &q, Eigen::Vector3d::UnitZ());
  PipelineFrame out;
  p.process(f, out);
  const PipelinePose& tt = out.poses[1];
  EXPECT_EQ(tt.status, protocol::CoilStatus::Ok);
  EXPECT_EQ(tt.pos_mm, Eigen::Vector3d(10, 20, 30));
  EXPECT_NEAR((tt.axis - Eigen::Vector3d(0.6, 0.0, 0.8)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(tt.has_rotation);
  const PipelinePose& tb = out.poses[2];
  EXPECT_TRUE(tb.has_rotation);
  EXPECT_NEAR((tb.axis - q * Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-6);  // local x, not z
  EXPECT_EQ(out.poses[0].status, protocol::CoilStatus::Missing);  // not in the frame
  EXPECT_EQ(out.poses[3].status, protocol::CoilStatus::Missing);
}

// With a 6-DOF reference and no left/right pair, the head frame is the reference's own frame at
// the first frame, and its full rotation tracks the head: coils rigid with the head keep their
// head-frame poses exactly while the head turns and moves.
TEST(StagePipeline, ASixDofReferenceAloneDefinesAndTracksTheHeadFrame) {
  const core::SensorLayout l = sixDofLayout();
  PipelineOptions o;
  o.rig = false;
  o.solve = false;
  o.live_palate = false;
  StagePipeline p(l, o);
  // The head: reference at the origin of the head, a jaw coil fixed in it.
  const Eigen::Vector3d jaw_in_head(55, -3, -60), jaw_axis_in_head = Eigen::Vector3d(1, 0, -1).normalized();
  Eigen::Isometry3d T0 = Eigen::Isometry3d::Identity();
  T0.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T0.translation() = Eigen::Vector3d(100, 50, -20);
  PipelineFrame out;
  for (int k = 0; k < 50; ++k) {
    Eigen::Isometry3d T = T0;  // device <- head, moving and turning
    T.linear() = Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix() * T0.linear();
    T.translation() += Eigen::Vector3d(0.4 * k, -0.2 * k, 0.1 * k);
    protocol::Frame f = protocol::Frame::posesFrame(4);
    const Eigen::Quaterniond q(T.linear());
    setPose(f, 0, T.translation(), &q, q * Eigen::Vector3d::UnitZ());
    setPose(f, 3, T * jaw_in_head, nullptr, T.linear() * jaw_axis_in_head);
    p.process(f, out);
    ASSERT_TRUE(out.in_head_frame) << k;
    // float32 records: sub-micrometre agreement over a 100 mm lever
    EXPECT_NEAR((out.poses[3].pos_mm - jaw_in_head).norm(), 0.0, 2e-3) << "frame " << k;
    EXPECT_NEAR((out.poses[3].axis - jaw_axis_in_head).norm(), 0.0, 1e-5) << "frame " << k;
    EXPECT_NEAR(out.poses[0].pos_mm.norm(), 0.0, 1e-3);  // the reference is the origin
  }
}

}  // namespace
}  // namespace emalive::server
