// The RTC3D client (Rtc3dSource) against the simulated NDI Wave (Rtc3dFakeDevice) and against
// scripted servers, over real loopback TCP: every frame in order with the values the source
// played, labels, byte orders, decimation, the measured rate, counter arithmetic, packets of
// every type between frames, a peer that stops mid-packet, the goodbye, a replaced device.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <future>

#include "drivers/replay/replay_source.hpp"
#include "drivers/rtc3d/rtc3d_fake_device.hpp"
#include "drivers/rtc3d/rtc3d_source.hpp"
#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "protocol/formats/sweep_random_reader.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/rtc3d/rtc3d_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::drivers {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using test::CollectingSink;
using test::DeferredSource;
using test::loopbackOptions;
using test::ScriptedPoseSource;
namespace rtc3d = protocol::rtc3d;

// A fake device playing `inner` from its first frame to a client that is already streaming.
struct Rig {
  explicit Rig(std::unique_ptr<FrameSource> inner, FakeDeviceOptions o = {}) {
    auto d = std::make_unique<DeferredSource>(std::move(inner));
    deferred = d.get();
    fake = std::make_unique<Rtc3dFakeDevice>(std::move(d), std::move(o));
    fake->start();
  }
  // Starts the client and releases the source once the client asked for frames.
  void startClient(Rtc3dSource& src, CollectingSink& sink) {
    src.start(sink);
    ASSERT_TRUE(fake->waitForCommand("streamframes", std::chrono::seconds(10)));
    deferred->release();
  }
  DeferredSource* deferred = nullptr;
  std::unique_ptr<Rtc3dFakeDevice> fake;
};

bool hasCounter(const std::vector<protocol::Frame>& frames, std::uint32_t counter) {
  return !frames.empty() && frames.back().device.counter == counter;
}

double axisDot(const protocol::Vec3& a, const protocol::Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The client's pose equals the played one: positions exactly, rotation as sent (quaternion) or
// the axis of phi/theta within float rounding.
void expectPoseAsPlayed(const protocol::DevicePose& got, const protocol::DevicePose& played, const std::string& where) {
  EXPECT_EQ(got.record.x_mm, played.record.x_mm) << where;
  EXPECT_EQ(got.record.y_mm, played.record.y_mm) << where;
  EXPECT_EQ(got.record.z_mm, played.record.z_mm) << where;
  EXPECT_TRUE(got.has_rotation) << where;
  protocol::Vec3 want_axis;
  if (played.has_rotation) {
    EXPECT_EQ(got.q_wxyz, played.q_wxyz) << where;
    want_axis = protocol::rotateLocalAxis({played.q_wxyz[0], played.q_wxyz[1], played.q_wxyz[2], played.q_wxyz[3]}, 2);
  } else {
    want_axis = protocol::axisFromAngles(played.record.phi_deg, played.record.theta_deg);
    if (std::fabs(played.record.theta_deg) < 89) {
      EXPECT_NEAR(got.record.phi_deg, played.record.phi_deg, 1e-3) << where;
      EXPECT_NEAR(got.record.theta_deg, played.record.theta_deg, 1e-3) << where;
    }
  }
  const protocol::Vec3 got_axis = protocol::axisFromAngles(got.record.phi_deg, got.record.theta_deg);
  EXPECT_GT(axisDot(got_axis, want_axis), 1 - 1e-9) << where;
  EXPECT_EQ(got.record.rms, played.record.rms) << where;
}

TEST(Rtc3dSource, DeliversEveryFrameInOrderWithThePlayedValuesAndTheDevicesLabels) {
  const std::vector<std::string> labels = {"REF", "TT", "TM", "TB", "UL", "LL"};
  const std::uint64_t n = 400;
  Rig rig(std::make_unique<ScriptedPoseSource>(6, 400.0, 10.0, n, labels));
  Rtc3dSource src(loopbackOptions(rig.fake->port()));
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitFor([&](const auto& f, const auto&) { return hasCounter(f, n - 1); }));
  src.stop();
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), n);
  for (std::uint64_t k = 0; k < n; ++k) {
    const protocol::Frame& f = frames[k];
    const protocol::Frame played = test::scriptedPoseFrame(k, 6, 400.0);
    ASSERT_EQ(f.seq, k);
    EXPECT_EQ(f.device.counter, k);
    EXPECT_EQ(f.device.timestamp_us, 2500 * k);
    EXPECT_NEAR(f.t_device_s, k / 400.0, 1e-12);
    EXPECT_GT(f.t_received_ns, 0);
    EXPECT_EQ(f.kind, protocol::FrameKind::Poses);
    EXPECT_EQ(f.sensors, 6);
    EXPECT_EQ(f.transmitters, 0);
    ASSERT_EQ(f.valid_mask, played.valid_mask) << "frame " << k;
    for (int i = 0; i < 6; ++i) {
      const auto& got = f.poses[static_cast<std::size_t>(i)];
      if (!played.channelValid(i)) {
        EXPECT_TRUE(std::isnan(got.record.x_mm));
        EXPECT_FALSE(got.has_rotation);
        continue;
      }
      expectPoseAsPlayed(got, played.poses[static_cast<std::size_t>(i)], "frame " + std::to_string(k) + " sensor " + std::to_string(i));
    }
  }
  const SourceCounters c = src.counters();
  EXPECT_EQ(c.frames, n);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.decode_errors, 0u);
  EXPECT_EQ(c.reconnects, 0u);
  EXPECT_EQ(c.counter_resets, 0u);
  const SourceDevice d = src.device();
  EXPECT_EQ(d.model, "NDI Wave");
  EXPECT_EQ(d.layout, "6 tools (6D)");
  EXPECT_EQ(d.frames, "poses");
  EXPECT_EQ(d.sensors, 6);
  EXPECT_EQ(d.transmitters, 0);
  EXPECT_EQ(d.labels, labels);
  EXPECT_DOUBLE_EQ(d.nominal_rate_hz, 400.0);
  EXPECT_DOUBLE_EQ(src.rateHz(), 400.0);
  EXPECT_EQ(d.peer, "127.0.0.1:" + std::to_string(rig.fake->port()));
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.frames_played, n);
  EXPECT_EQ(st.frames_sent, n);
  EXPECT_EQ(st.connections, 1u);
}

TEST(Rtc3dSource, ReplaysTheAg501SessionWithThePosFilesValuesWithinFloatRounding) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  const std::string path = (test::sharedDataDir() / "ag501-greek/0021.pos").string();
  ReplayOptions ro;
  ro.path = path;
  ro.speed = 20;
  auto replay = std::make_unique<ReplaySource>(ro);
  const std::vector<std::string> names = replay->header().channel_names;
  const int channels = replay->header().channels;
  const double rate = replay->rateHz();
  Rig rig(std::move(replay));
  Rtc3dSource src(loopbackOptions(rig.fake->port()));
  CollectingSink sink;
  rig.startClient(src, sink);
  const std::size_t want = 1000;  // 4 s of the session, 0.2 s at speed 20
  ASSERT_TRUE(sink.waitForFrames(want));
  src.stop();
  const auto frames = sink.frames();
  protocol::SweepRandomReader file(path);
  std::vector<float> v(static_cast<std::size_t>(file.valuesPerSample()));
  std::size_t poses = 0;
  for (std::size_t k = 0; k < want; ++k) {
    const protocol::Frame& f = frames[k];
    ASSERT_EQ(f.seq, k);
    ASSERT_EQ(f.sensors, channels);
    EXPECT_NEAR(f.t_device_s, k / rate, 1e-6);
    file.read(k, v.data());
    for (int i = 0; i < channels; ++i) {
      const float* r = &v[static_cast<std::size_t>(i * 7)];
      const bool played = std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]) && std::isfinite(r[3]) && std::isfinite(r[4]);
      ASSERT_EQ(f.channelValid(i), played) << "sample " << k << " sensor " << i;
      if (!played) continue;
      protocol::DevicePose want_pose;
      want_pose.record = {r[0], r[1], r[2], r[3], r[4], r[5], r[6]};
      expectPoseAsPlayed(f.poses[static_cast<std::size_t>(i)], want_pose, "sample " + std::to_string(k) + " sensor " + std::to_string(i));
      ++poses;
    }
  }
  EXPECT_GT(poses, want * 4);
  std::vector<std::string> want_labels = names;
  want_labels.resize(static_cast<std::size_t>(channels));
  for (std::size_t i = 0; i < want_labels.size(); ++i)
    if (want_labels[i].empty()) want_labels[i] = "Sensor" + std::to_string(i + 1);
  EXPECT_EQ(src.device().labels, want_labels);
  EXPECT_DOUBLE_EQ(src.device().nominal_rate_hz, rate);
  EXPECT_EQ(src.counters().gaps, 0u);
}

TEST(Rtc3dSource, LabelsGivenToTheDeviceArriveThroughTheXmlWithEntities) {
  FakeDeviceOptions o;
  o.labels = {"Tongue & tip", "<jaw>"};
  Rig rig(std::make_unique<ScriptedPoseSource>(3, 400.0, 10.0, 20), o);
  Rtc3dSource src(loopbackOptions(rig.fake->port()));
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitForFrames(20));
  src.stop();
  EXPECT_THAT(src.device().labels, ElementsAre("Tongue & tip", "<jaw>", "Sensor3"));
}

TEST(Rtc3dSource, TheMeasuredRateFollowsTheDeviceTimestamps) {
  // 400 Hz device time played 8x faster: arrival times say 3200 Hz, the timestamps 400 Hz.
  Rig rig(std::make_unique<ScriptedPoseSource>(4, 400.0, 8.0, 1000));
  Rtc3dSource src(loopbackOptions(rig.fake->port()));
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitFor([&](const auto& f, const auto&) { return hasCounter(f, 999); }));
  src.stop();
  EXPECT_NEAR(src.device().measured_rate_hz, 400.0, 0.5);
}

TEST(Rtc3dSource, LittleEndianPayloadsAreAskedForAndDecoded) {
  Rig rig(std::make_unique<ScriptedPoseSource>(5, 400.0, 10.0, 50));
  Rtc3dSource src(loopbackOptions(rig.fake->port()), rtc3d::ByteOrder::LittleEndian);
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitFor([&](const auto& f, const auto&) { return hasCounter(f, 49); }));
  src.stop();
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), 50u);
  for (std::uint64_t k = 0; k < 50; ++k) {
    const protocol::Frame played = test::scriptedPoseFrame(k, 5, 400.0);
    EXPECT_EQ(frames[k].valid_mask, played.valid_mask);
    EXPECT_EQ(frames[k].poses[1].record.y_mm, played.poses[1].record.y_mm);
  }
  EXPECT_EQ(src.counters().decode_errors, 0u);
  EXPECT_THAT(rig.fake->commandsReceived(), ::testing::Contains("SetByteOrder LittleEndian"));
}

TEST(Rtc3dSource, TheFrequencyOptionDecimatesWithoutCountingTheSkippedFramesAsGaps) {
  Rig rig(std::make_unique<ScriptedPoseSource>(2, 400.0, 10.0, 400));
  Rtc3dSource src(loopbackOptions(rig.fake->port(), 100.0));
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitFor([&](const auto& f, const auto&) { return hasCounter(f, 396); }));
  src.stop();
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), 100u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].device.counter, 4 * k);
    EXPECT_EQ(frames[k].seq, k);  // frames as delivered
  }
  EXPECT_EQ(src.counters().gaps, 0u);
  EXPECT_THAT(rig.fake->commandsReceived(), ::testing::Contains("StreamFrames Frequency:100 6D"));
}

TEST(Rtc3dSource, StopSendsStreamFramesStopAndByeAfterTheOpeningCommands) {
  Rig rig(std::make_unique<ScriptedPoseSource>(2, 400.0, 1.0, 100000));
  Rtc3dSource src(loopbackOptions(rig.fake->port()));
  CollectingSink sink;
  rig.startClient(src, sink);
  ASSERT_TRUE(sink.waitForFrames(5));
  const auto t0 = std::chrono::steady_clock::now();
  src.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
  ASSERT_TRUE(rig.fake->waitForCommand("bye", std::chrono::seconds(10)));
  EXPECT_THAT(rig.fake->commandsReceived(), ElementsAre("Version 1.0", "SetByteOrder BigEndian", "SendParameters All",
                                                        "StreamFrames AllFrames 6D", "StreamFrames Stop", "Bye"));
  EXPECT_EQ(src.status().state, SourceState::Disconnected);
}

TEST(Rtc3dSource, ReconnectsWhenTheDeviceIsReplacedOnTheSamePortAndCountsTheCounterReset) {
  auto first = std::make_unique<Rig>(std::make_unique<ScriptedPoseSource>(3, 400.0, 4.0, 100000));
  const std::uint16_t port = first->fake->port();
  Rtc3dSource src(loopbackOptions(port));
  CollectingSink sink;
  first->startClient(src, sink);
  ASSERT_TRUE(sink.waitForFrames(30));
  first.reset();  // the device goes away
  FakeDeviceOptions o;
  o.port = port;
  Rig second(std::make_unique<ScriptedPoseSource>(3, 400.0, 4.0, 100000), o);
  ASSERT_TRUE(second.fake->waitForCommand("streamframes", std::chrono::seconds(10)));
  const std::size_t before = sink.frames().size();
  second.deferred->release();
  // Its numbering starts again at 0: a restarted device, not a gap.
  ASSERT_TRUE(sink.waitFor([&](const auto& f, const auto&) { return f.size() >= before + 30 && f.back().device.counter >= 29; }));
  src.stop();
  const auto frames = sink.frames();
  for (std::size_t k = 1; k < frames.size(); ++k) ASSERT_GT(frames[k].seq, frames[k - 1].seq) << k;
  const SourceCounters c = src.counters();
  EXPECT_EQ(c.reconnects, 1u);
  EXPECT_EQ(c.counter_resets, 1u);
  EXPECT_EQ(c.decode_errors, 0u);
  EXPECT_EQ(second.fake->stats().connections, 1u);
}

// ---- against scripted servers ----

rtc3d::Bytes dataPacket(std::uint32_t frame_number, int tools = 2, rtc3d::ByteOrder o = rtc3d::ByteOrder::BigEndian) {
  rtc3d::DataFrame df;
  rtc3d::Component c;
  c.frame_number = frame_number;
  c.timestamp_us = 1000ull * frame_number;
  for (int i = 0; i < tools; ++i) c.tools.push_back({1, 0, 0, 0, float(frame_number), float(i), 0, 0});
  df.components.push_back(c);
  return rtc3d::encodeDataFramePacket(df, o);
}

rtc3d::Bytes parametersPacket(std::vector<std::string> labels, double hz) {
  rtc3d::Parameters p;
  p.tool_labels = std::move(labels);
  p.frequency_hz = hz;
  return rtc3d::encodeTextPacket(rtc3d::PacketType::Xml, rtc3d::makeParametersXml(p));
}

TEST(Rtc3dSource, AcceptsCommandErrorXmlNoDataAndC3dPacketsBetweenFramesAndCountsErrors) {
  test::ScriptedServer server([](int fd, int) {
    using rtc3d::PacketType;
    // An error before any frame (e.g. a refused command), then everything a server may send.
    test::writeAll(fd, rtc3d::encodeTextPacket(PacketType::Error, "Error-not recording"));
    rtc3d::Bytes b = rtc3d::encodeTextPacket(PacketType::Command, "Version 1.0 OK");
    const rtc3d::Bytes xml = parametersPacket({"A", "B"}, 100);
    b.insert(b.end(), xml.begin(), xml.end());
    for (const rtc3d::Bytes& p : {dataPacket(0), rtc3d::encodeEmptyPacket(PacketType::NoData),
                                  rtc3d::encodeTextPacket(PacketType::Command, "StreamFrames"), dataPacket(1),
                                  rtc3d::encodeTextPacket(PacketType::Error, "Error-something"),
                                  rtc3d::encodePacket(PacketType::C3dFile, rtc3d::Bytes(100, 7)),
                                  rtc3d::encodePacket(9, nullptr, 0), dataPacket(2)})
      b.insert(b.end(), p.begin(), p.end());
    // In pieces of 5 bytes: packets arrive split anywhere.
    for (std::size_t at = 0; at < b.size(); at += 5) test::writeAll(fd, b.data() + at, std::min<std::size_t>(5, b.size() - at));
    test::waitForClose(fd);
  });
  Rtc3dSource src(loopbackOptions(server.port()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return f.size() >= 3; }));
  src.stop();
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), 3u);
  for (std::uint32_t k = 0; k < 3; ++k) {
    EXPECT_EQ(frames[k].device.counter, k);
    EXPECT_EQ(frames[k].poses[1].record.x_mm, float(k));
    EXPECT_EQ(frames[k].poses[1].record.y_mm, 1.0f);
  }
  EXPECT_EQ(src.counters().decode_errors, 3u);  // two error packets, one unknown type
  EXPECT_EQ(src.counters().reconnects, 0u);
  EXPECT_THAT(src.device().labels, ElementsAre("A", "B"));
  bool reason_seen = false;
  for (const auto& s : sink.statuses()) reason_seen = reason_seen || s.reason == "device error: Error-not recording";
  EXPECT_TRUE(reason_seen);
}

TEST(Rtc3dSource, TheParametersGiveSensorsLabelsAndRateBeforeTheFirstFrame) {
  std::promise<void> checked;
  std::shared_future<void> go = checked.get_future().share();
  test::ScriptedServer server([go](int fd, int) {
    test::writeAll(fd, parametersPacket({"a", "b", "", "d"}, 250));
    // An error packet after the XML: its status reason tells the test the XML was taken.
    test::writeAll(fd, rtc3d::encodeTextPacket(rtc3d::PacketType::Error, "Error-marker"));
    go.wait_for(std::chrono::seconds(10));
    test::writeAll(fd, dataPacket(0, 2));
    test::waitForClose(fd);
  });
  Rtc3dSource src(loopbackOptions(server.port()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitFor([](const auto&, const auto& st) { return !st.empty() && st.back().reason == "device error: Error-marker"; }));
  SourceDevice d = src.device();
  EXPECT_EQ(d.sensors, 4);
  EXPECT_EQ(d.layout, "4 tools (6D)");
  EXPECT_THAT(d.labels, ElementsAre("a", "b", "Sensor3", "d"));
  EXPECT_DOUBLE_EQ(d.nominal_rate_hz, 250);
  checked.set_value();
  ASSERT_TRUE(sink.waitForFrames(1));
  src.stop();
  d = src.device();  // the data frames' tool count wins
  EXPECT_EQ(d.sensors, 2);
  EXPECT_THAT(d.labels, ElementsAre("a", "b"));
}

TEST(Rtc3dSource, FrameNumbersWrapRepeatJumpAndGoBackAsCounted) {
  test::ScriptedServer server([](int fd, int) {
    for (std::uint32_t fn : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 0u, 2u, 1u, 7u}) test::writeAll(fd, dataPacket(fn));
    test::waitForClose(fd);
  });
  Rtc3dSource src(loopbackOptions(server.port()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == 7; }));
  src.stop();
  std::vector<std::uint64_t> seqs;
  for (const auto& f : sink.frames()) seqs.push_back(f.seq);
  const std::uint64_t s = 0xFFFFFFFEu;
  // wrap continues; the repeat is dropped; 0 -> 2 skips one; 2 -> 1 is a restart; 1 -> 7 skips 5
  EXPECT_THAT(seqs, ElementsAre(s, s + 1, s + 2, s + 4, s + 5, s + 11));
  const SourceCounters c = src.counters();
  EXPECT_EQ(c.gaps, 2u);
  EXPECT_EQ(c.missing_frames, 6u);
  EXPECT_EQ(c.repeats, 1u);
  EXPECT_EQ(c.counter_resets, 1u);
}

TEST(Rtc3dSource, ASizeBelowEightIsADecodeErrorAndAReconnect) {
  test::ScriptedServer server([](int fd, int connection) {
    test::writeAll(fd, dataPacket(static_cast<std::uint32_t>(10 * connection)));
    if (connection == 1) test::writeAll(fd, rtc3d::Bytes{0, 0, 0, 4, 0, 0, 0, 3});
    test::waitForClose(fd);
  });
  Rtc3dSource src(loopbackOptions(server.port()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == 20; }));
  src.stop();
  EXPECT_EQ(src.counters().decode_errors, 1u);
  EXPECT_EQ(src.counters().reconnects, 1u);
  bool named = false;
  for (const auto& s : sink.statuses()) named = named || s.reason.find("size 4") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Rtc3dSource, APeerThatStopsMidPacketDoesNotHangTheClient) {
  test::ScriptedServer server([&](int fd, int) {
    const rtc3d::Bytes a = dataPacket(1), b = dataPacket(2);
    test::writeAll(fd, a);
    test::writeAll(fd, b.data(), b.size() / 2);  // then nothing, connection open
    test::waitForClose(fd);
  });
  Rtc3dOptions o = loopbackOptions(server.port());
  o.net.silence_timeout_ms = 300;
  Rtc3dSource src(o);
  CollectingSink sink;
  src.start(sink);
  // The silence watchdog drops the connection and the client connects again.
  ASSERT_TRUE(sink.waitFor([](const auto&, const auto& st) {
    int connected = 0;
    bool silent = false;
    for (const auto& s : st) {
      silent = silent || (s.state == SourceState::Disconnected && s.reason.find("no data") != std::string::npos);
      connected += s.reason.rfind("connected to", 0) == 0;
    }
    return silent && connected >= 2;
  }));
  const auto t0 = std::chrono::steady_clock::now();
  src.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
  EXPECT_GE(src.counters().decode_errors, 1u);  // the half packet
  EXPECT_GE(src.counters().reconnects, 1u);
  EXPECT_GE(sink.frames().size(), 1u);
}

}  // namespace
}  // namespace emalive::drivers
