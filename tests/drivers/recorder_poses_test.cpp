// Recording pose frames losslessly and replaying them: a recording of the device's poses (with
// rotations, counters, a recording bit, gaps in the sequence, missing sensors) written as an
// AG50x .pos with the frame log, replayed through replay:, gives the same frames again, field by
// field. Shapes the files cannot hold, and a shape that changes, are named errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "drivers/replay/replay_source.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/pipeline/recorder.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Frame k of a 5-tool Wave-like session: tool 2 missing every 7th frame, frame numbers with a
// jump of 3 after k = 9, quaternions on every tool, the recording bit from k = 4.
protocol::Frame waveFrame(int k) {
  protocol::Frame f = protocol::Frame::posesFrame(5);
  const std::uint64_t seq = 1000 + static_cast<std::uint64_t>(k) + (k > 9 ? 3 : 0);
  f.seq = seq;
  f.t_device_s = 0.0025 * static_cast<double>(seq);
  f.t_received_ns = 123456789 + 2'500'000LL * k;
  f.device.counter = static_cast<std::uint32_t>(seq);
  f.device.timestamp_us = 2500 * seq;
  f.device.sweep_recording = k >= 4;
  f.device.sweep_number = 7;
  for (int c = 0; c < 5; ++c) {
    if (c == 2 && k % 7 == 0) continue;  // all 0xFF on the wire: NaN, no rotation, invalid
    protocol::DevicePose& p = f.poses[static_cast<std::size_t>(c)];
    p.record = {float(10 * c + 0.1 * k), float(-3.5 + c), float(0.01 * k * c), float(20 + c), float(-10 - k), 0.125f * c, 0.0f};
    const double a = 0.05 * k + c;
    p.q_wxyz = {float(std::cos(a / 2)), float(std::sin(a / 2) * 0.6), 0.0f, float(std::sin(a / 2) * 0.8)};
    p.has_rotation = true;
    f.valid_mask |= 1u << c;
  }
  return f;
}

RecorderOptions poseOptions(const std::filesystem::path& dir) {
  RecorderOptions o;
  o.dir = dir;
  o.source = "rtc3d:test";
  o.rate_hz = 400;
  o.shape = std::nullopt;  // a network device: from the first frame
  return o;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

TEST(RecorderPoses, PoseFramesReplayAsTheSameFramesFieldByField) {
  test::TempDir dir;
  const int n = 40;
  {
    Recorder rec(poseOptions(dir.path()));
    rec.start();
    EXPECT_EQ(rec.dataPath(), dir.path() / "0001");  // no file before the first frame
    for (int k = 0; k < n; ++k) rec.onFrame(waveFrame(k));
    rec.stop();
    EXPECT_EQ(rec.dataPath(), dir.path() / "0001.pos");
    EXPECT_EQ(rec.error(), "");
  }
  const nlohmann::json side = readJson(dir / "0001.json");
  EXPECT_EQ(side["files"]["pos"], "0001.pos");
  EXPECT_EQ(side["files"]["frames"], "0001.frames");
  EXPECT_FALSE(side["files"].contains("amp"));
  EXPECT_EQ(side["frames"], n);
  EXPECT_EQ(side["gaps"].size(), 1u);
  EXPECT_EQ(side["gaps"][0]["missing"], 3);

  // The .pos is an ordinary AG50x file for every other tool: V003, 5 channels, 400 Hz.
  protocol::PosStreamReader pos((dir / "0001.pos").string());
  EXPECT_EQ(pos.header().format, protocol::SweepFormat::Ag50xPos);
  EXPECT_EQ(pos.header().channels, 5);
  EXPECT_DOUBLE_EQ(pos.header().rate_hz, 400.0);

  drivers::ReplayOptions ro;
  ro.path = (dir / "0001.pos").string();
  ro.speed = 0;
  drivers::ReplaySource replay(ro);
  EXPECT_TRUE(replay.hasFrameLog());
  EXPECT_EQ(replay.frameKind(), protocol::FrameKind::Poses);
  test::CollectingSink sink;
  replay.start(sink);
  ASSERT_TRUE(sink.waitForState(drivers::SourceState::Disconnected));
  replay.stop();
  const auto got = sink.frames();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const protocol::Frame want = waveFrame(k);
    const protocol::Frame& g = got[static_cast<std::size_t>(k)];
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(g.kind, protocol::FrameKind::Poses);
    EXPECT_EQ(g.sensors, 5);
    EXPECT_EQ(g.seq, want.seq);
    EXPECT_EQ(g.t_device_s, want.t_device_s);
    EXPECT_EQ(g.device.counter, want.device.counter);
    EXPECT_EQ(g.device.timestamp_us, want.device.timestamp_us);
    EXPECT_EQ(g.device.sweep_recording, want.device.sweep_recording);
    EXPECT_EQ(g.device.sweep_number, want.device.sweep_number);
    EXPECT_EQ(g.valid_mask, want.valid_mask);
    for (int c = 0; c < 5; ++c) {
      const auto& a = g.poses[static_cast<std::size_t>(c)];
      const auto& b = want.poses[static_cast<std::size_t>(c)];
      const float* ra = &a.record.x_mm;
      const float* rb = &b.record.x_mm;
      for (int v = 0; v < 7; ++v) EXPECT_TRUE(sameBits(ra[v], rb[v])) << "sensor " << c << " value " << v;
      EXPECT_EQ(a.has_rotation, b.has_rotation) << "sensor " << c;
      if (b.has_rotation) {
        for (int q = 0; q < 4; ++q) {
          EXPECT_TRUE(sameBits(a.q_wxyz[static_cast<std::size_t>(q)], b.q_wxyz[static_cast<std::size_t>(q)]));
        }
      }
    }
  }
}

TEST(RecorderPoses, AnAg501sAmplitudesAndHeadPosesAreKeptBesideThePoses) {
  test::TempDir dir;
  protocol::Frame f = protocol::Frame::posesFrame(16);
  f.transmitters = 9;
  for (int i = 0; i < 16 * 9; ++i) f.amp[static_cast<std::size_t>(i)] = float(i);
  f.has_head_poses = true;
  for (int c = 0; c < 16; ++c) f.head_poses[static_cast<std::size_t>(c)] = {float(c), 0, 0, 0, 0, 0, 0};
  Recorder rec(poseOptions(dir.path()));
  rec.start();
  for (int k = 0; k < 3; ++k) {
    f.seq = static_cast<std::uint64_t>(k);
    rec.onFrame(f);
  }
  rec.stop();
  const nlohmann::json side = readJson(dir / "0001.json");
  EXPECT_EQ(side["files"]["amp"], "0001.amp");
  EXPECT_EQ(side["files"]["head_pos"], "0001.head.pos");
  drivers::ReplayOptions ro;
  ro.path = (dir / "0001.amp").string();
  ro.speed = 0;
  drivers::ReplaySource amp(ro);  // an AG50x .amp of 16 x 9
  EXPECT_EQ(amp.samples(), 3u);
  EXPECT_EQ(amp.header().transmitters, 9);
  protocol::PosStreamReader head((dir / "0001.head.pos").string());
  EXPECT_EQ(head.header().channels, 16);
}

TEST(RecorderPoses, AChangeOfShapeStopsTheRecordingWithANamedError) {
  test::TempDir dir;
  Recorder rec(poseOptions(dir.path()));
  rec.start();
  rec.onFrame(waveFrame(0));
  rec.onFrame(waveFrame(1));
  rec.onFrame(protocol::Frame::posesFrame(8));  // the device came back with 8 tools
  rec.onFrame(waveFrame(2));
  rec.stop();
  EXPECT_NE(rec.error().find("now delivers poses of 8 sensors"), std::string::npos) << rec.error();
  EXPECT_EQ(rec.stats().frames_written, 2u);
  EXPECT_EQ(readJson(dir / "0001.json")["frames"], 2);
}

TEST(RecorderPoses, AmplitudesNoFormatHoldsAreANamedError) {
  test::TempDir dir;
  RecorderOptions o = poseOptions(dir.path());
  o.shape = FrameShape{protocol::FrameKind::Amplitudes, 8, 6, false};
  Recorder rec(o);
  try {
    rec.start();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("AG500 .amp (12 x 6) or AG50x .amp (N x 9)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace emalive::server
