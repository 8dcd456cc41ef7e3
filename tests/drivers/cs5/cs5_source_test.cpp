// The cs5 client against the cs5 fake device over real loopback TCP. Most tests play frames in
// lock-step (the next frame only once the client has delivered the last), so every played frame
// must come out exactly once, whatever the fault: the counts can be compared exactly with what
// the server says it served.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bitset>
#include <cmath>
#include <cstring>
#include <iostream>

#include "drivers/cs5/cs5_fake_device.hpp"
#include "drivers/cs5/cs5_source.hpp"
#include "drivers/replay/replay_source.hpp"
#include "tests/drivers/cs5/cs5_test_support.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::drivers {
namespace {

using protocol::Frame;
using protocol::FrameKind;
using test::CollectingSink;
using test::RawSocket;
using test::StepSource;

// A fake device playing a StepSource, and a client of it.
struct Bench {
  explicit Bench(FakeDeviceOptions o = {}, Cs5Use use = Cs5Use::Amplitudes, double rate_hz = 200.0) {
    auto s = std::make_unique<StepSource>(rate_hz);
    step = s.get();
    device = makeCs5FakeDevice(std::move(s), std::move(o));
    device->start();
    client = std::make_unique<Cs5Source>(test::cs5ClientOptions(device->port(), use));
  }
  Bench(FakeDeviceOptions o, Cs5Options client_options) : Bench(std::move(o)) {
    client_options.net.port = device->port();
    client = std::make_unique<Cs5Source>(client_options);
  }
  ~Bench() {
    client->stop();
    device->stop();
  }
  void start() { client->start(sink); }
  // Plays the frames one by one, each once the client has delivered the one before.
  ::testing::AssertionResult playInLockStep(const std::vector<Frame>& frames) {
    const std::size_t before = sink.frames().size();
    for (std::size_t i = 0; i < frames.size(); ++i) {
      step->play(frames[i]);
      if (!sink.waitForFrames(before + i + 1, std::chrono::seconds(20)))
        return ::testing::AssertionFailure() << "the client did not deliver played frame " << i << " (status '"
                                             << client->status().reason << "')";
    }
    return ::testing::AssertionSuccess();
  }
  StepSource* step = nullptr;  // owned by the device
  std::unique_ptr<FakeDeviceServer> device;
  std::unique_ptr<Cs5Source> client;
  CollectingSink sink;
};

std::vector<Frame> ag500Frames(std::uint64_t first, std::uint64_t n) {
  std::vector<Frame> v;
  for (std::uint64_t s = first; s < first + n; ++s) v.push_back(test::makeFrame(s));
  return v;
}

// Pose frames of n sensors (every position valid) with 9 amplitudes per sensor.
std::vector<Frame> poseFrames(int n, std::uint64_t count, bool with_head = false) {
  std::vector<Frame> v;
  for (std::uint64_t s = 0; s < count; ++s) {
    Frame f = Frame::posesFrame(n);
    f.seq = s;
    f.transmitters = 9;
    for (int c = 0; c < n; ++c) {
      const float b = static_cast<float>(s) + 0.01f * static_cast<float>(c);
      f.poses[static_cast<std::size_t>(c)].record = {b, -b, 2 * b, 10.0f + c, -20.0f + c, 0.5f, 0.0f};
      if (with_head) f.head_poses[static_cast<std::size_t>(c)] = {b + 1000, b, b, 1, 2, 3, 4};
      for (int t = 0; t < 9; ++t) f.at(c, t) = b + 0.1f * static_cast<float>(t);
    }
    f.has_head_poses = with_head;
    f.valid_mask = protocol::lowBits(n);
    v.push_back(f);
  }
  return v;
}

bool sameFloats(const float* a, const float* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

void expectStrictlyIncreasing(const std::vector<Frame>& got) {
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_GT(got[i].seq, got[i - 1].seq) << "frame " << i;
}

TEST(Cs5Source, DeliversEveryPlayedFrameInOrderWithThePlayedValues) {
  Bench b;
  b.start();
  const std::vector<Frame> played = ag500Frames(0, 150);
  ASSERT_TRUE(b.playInLockStep(played));
  const std::vector<Frame> got = b.sink.frames();
  ASSERT_EQ(got.size(), played.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const Frame& f = got[i];
    ASSERT_EQ(f.seq, i);
    EXPECT_EQ(f.kind, FrameKind::Amplitudes);
    ASSERT_TRUE(f.isAg500Amplitudes());
    EXPECT_TRUE(sameFloats(f.amp.data(), played[i].amp.data(), 72)) << "frame " << i;
    EXPECT_EQ(f.valid_mask, 0xFFFu);  // every amplitude finite
    EXPECT_TRUE(std::isnan(f.poses[0].record.x_mm));  // no solver given to the fake device
    EXPECT_EQ(f.device.counter, i);
    EXPECT_FALSE(f.device.sweep_recording);
    EXPECT_DOUBLE_EQ(f.t_device_s, static_cast<double>(i) / 200.0);
    EXPECT_GT(f.t_received_ns, 0);
  }
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.frames, played.size());
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.missing_frames, 0u);
  EXPECT_EQ(c.decode_errors, 0u);
  EXPECT_EQ(c.reconnects, 0u);
  EXPECT_EQ(c.counter_resets, 0u);
  EXPECT_EQ(b.device->stats().frames_sent, played.size());
  EXPECT_EQ(b.device->stats().frames_played, played.size());
  const SourceDevice d = b.client->device();
  EXPECT_EQ(d.model, "AG500");
  EXPECT_EQ(d.layout, "AG500 12 sensors x 6 transmitters (960-byte replies)");
  EXPECT_EQ(d.frames, "amplitudes");
  EXPECT_EQ(d.sensors, 12);
  EXPECT_EQ(d.transmitters, 6);
  EXPECT_EQ(d.nominal_rate_hz, 200.0);
  EXPECT_TRUE(d.has_sweep);
  EXPECT_EQ(d.peer, "127.0.0.1:" + std::to_string(b.device->port()));
  EXPECT_EQ(b.client->rateHz(), 200.0);
  EXPECT_TRUE(b.sink.waitForState(SourceState::Streaming));
}

// The played source may release frames in a burst (its thread woke late on a loaded machine);
// the simulated device serves them one per poll, in order, so that a client polling above the
// rate misses none of them, as with the real device on a quiet machine.
TEST(Cs5Source, ABurstOfPlayedFramesIsServedInOrderOnePerPoll) {
  Bench b;
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 1)));
  for (const Frame& f : ag500Frames(1, 20)) b.step->play(f);  // 20 frames at once
  ASSERT_TRUE(b.sink.waitForFrames(21, std::chrono::seconds(20)));
  const auto got = b.sink.frames();
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].seq, i);
  EXPECT_EQ(b.client->counters().gaps, 0u);
  EXPECT_EQ(b.device->stats().frames_sent, 21u);
}

TEST(Cs5Source, PollsAtThePollRateOnAnAbsoluteSchedule) {
  Bench b;
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 1)));
  const std::uint64_t p0 = b.client->pollsSent();
  const auto t0 = std::chrono::steady_clock::now();
  // Waiting on a condition that never holds: a fixed observation window of the polling.
  b.sink.waitFor([](const auto&, const auto&) { return false; }, std::chrono::milliseconds(250));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double polls_per_s = static_cast<double>(b.client->pollsSent() - p0) / s;
  std::cout << "[ cs5 ] " << polls_per_s << " polls/s on loopback at poll_hz=1000\n";
  RecordProperty("polls_per_s", std::to_string(polls_per_s));
  EXPECT_LE(polls_per_s, 1100.0) << "never faster than poll_hz";
  EXPECT_GT(polls_per_s, 50.0);
  EXPECT_EQ(b.client->counters().frames, 1u);
}

TEST(Cs5Source, DropsRepeatedSamplesAndCountsThem) {
  FakeDeviceOptions o;
  o.faults.counter_repeat_every_s = 0.05;  // every 10 frames at 200 Hz
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 40)));
  const std::vector<Frame> got = b.sink.frames();
  ASSERT_EQ(got.size(), 40u);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].seq, i);
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.repeats, 4u);
  const SourceCounters c = b.client->counters();
  EXPECT_GE(c.repeats, st.repeats);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.counter_resets, 0u);
  EXPECT_EQ(st.frames_sent, 40u);
}

TEST(Cs5Source, CounterJumpsGiveExactlyTheSkippedValuesAsMissingFrames) {
  FakeDeviceOptions o;
  o.faults.counter_jump_every_s = 0.05;  // every 10 frames
  o.faults.counter_jump = 5;
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 40)));
  const std::vector<Frame> got = b.sink.frames();
  ASSERT_EQ(got.size(), 40u);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].seq, i + 5 * ((i + 1) / 10)) << "frame " << i;
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.counter_jumps, 4u);
  EXPECT_EQ(st.frames_skipped_by_jumps, 20u);
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.gaps, st.counter_jumps);
  EXPECT_EQ(c.missing_frames, st.frames_skipped_by_jumps);
  EXPECT_EQ(c.frames, 40u);
  EXPECT_EQ(c.counter_resets, 0u);
}

TEST(Cs5Source, TruncatedRepliesAreDecodeErrorsFollowedByAReconnect) {
  FakeDeviceOptions o;
  o.faults.truncate_every_s = 0.1;  // every 20 frames
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 40)));
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.truncated, 2u);
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.decode_errors, st.truncated);
  EXPECT_EQ(c.reconnects, st.truncated);
  EXPECT_EQ(c.frames, 40u) << "the sample of a truncated reply is fetched again after the reconnect";
  EXPECT_EQ(c.gaps, 0u);
  expectStrictlyIncreasing(b.sink.frames());
  EXPECT_EQ(st.connections, 3u);
}

TEST(Cs5Source, OversizedRepliesAreDecodeErrorsFollowedByAReconnect) {
  FakeDeviceOptions o;
  o.faults.oversize_every_s = 0.1;
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 40)));
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.oversized, 2u);
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.decode_errors, st.oversized);
  EXPECT_EQ(c.reconnects, st.oversized);
  EXPECT_EQ(c.frames, 40u);
  EXPECT_EQ(c.gaps, 0u);
  expectStrictlyIncreasing(b.sink.frames());
  bool named = false;
  for (const auto& s : b.sink.statuses()) named = named || s.reason.find("beyond the 960-byte reply") != std::string::npos ||
                                                         s.reason.find("unexpected bytes after the 960-byte reply") != std::string::npos;
  EXPECT_TRUE(named) << "a status reason names the extra bytes";
}

TEST(Cs5Source, ShortRepliesAreDecodeErrorsEndedByTheReplyTimeout) {
  FakeDeviceOptions o;
  o.faults.wrong_size_every_s = 0.1;
  Cs5Options co = test::cs5ClientOptions(0);
  co.net.silence_timeout_ms = 200;
  Bench b(o, co);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 30)));
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.wrong_sized, 1u);
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.decode_errors, st.wrong_sized);
  EXPECT_EQ(c.reconnects, st.wrong_sized);
  EXPECT_EQ(c.frames, 30u);
  bool timed_out = false;
  for (const auto& s : b.sink.statuses()) timed_out = timed_out || s.reason.find("no data from") != std::string::npos;
  EXPECT_TRUE(timed_out);
}

TEST(Cs5Source, ReconnectsAfterTheDeviceDropsTheConnectionWithoutLosingAFrame) {
  FakeDeviceOptions o;
  o.faults.drop_connection_every_s = 0.1;
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 40)));
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.dropped_connections, 2u);
  const SourceCounters c = b.client->counters();
  EXPECT_EQ(c.reconnects, 2u);
  EXPECT_EQ(c.decode_errors, 0u);
  EXPECT_EQ(c.frames, 40u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(st.frames_sent, 40u) << "a sample fetched again after a reconnect is not new";
}

TEST(Cs5Source, ADeviceThatStopsAnsweringIsReportedStalledAndRecovers) {
  FakeDeviceOptions o;
  o.faults.stall_ms = 300;  // > the client's stall_ms 150, < its silence_ms 400
  o.faults.stall_every_s = 0.1;
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 30)));
  const FakeDeviceStats st = b.device->stats();
  EXPECT_EQ(st.stalls, 1u);
  const SourceCounters c = b.client->counters();
  EXPECT_GE(c.stalls, 1u);
  EXPECT_EQ(c.frames, 30u);
  std::vector<SourceState> states;
  for (const auto& s : b.sink.statuses()) states.push_back(s.state);
  const auto stalled = std::find(states.begin(), states.end(), SourceState::Stalled);
  ASSERT_NE(stalled, states.end());
  EXPECT_NE(std::find(stalled, states.end(), SourceState::Streaming), states.end()) << "streaming again after it";
  EXPECT_EQ(c.reconnects, 0u) << "a stall shorter than silence_ms is not a lost connection";
}

TEST(Cs5Source, MissingSensorsAreInvalidInThePoseFrames) {
  FakeDeviceOptions o;
  o.faults.missing_tool_p = 0.25;
  o.faults.seed = 9;
  Bench b(o);
  b.start();
  ASSERT_TRUE(b.playInLockStep(poseFrames(16, 40)));
  std::uint64_t invalid = 0;
  for (const Frame& f : b.sink.frames()) {
    ASSERT_EQ(f.kind, FrameKind::Poses);
    ASSERT_EQ(f.sensors, 16);
    for (int ch = 0; ch < 16; ++ch)
      if (!f.channelValid(ch)) {
        ++invalid;
        EXPECT_TRUE(std::isnan(f.poses[static_cast<std::size_t>(ch)].record.x_mm));
      }
  }
  EXPECT_GT(invalid, 0u);
  EXPECT_EQ(invalid, b.device->stats().missing_items);
}

TEST(Cs5Source, Ag500PositionsGivePoseFramesAndAmplitudesGiveAmplitudeFrames) {
  FakeDeviceOptions o;
  o.solve_poses = [](Frame& f) {
    for (int c = 0; c < 12; ++c) {
      const float v = f.amp[static_cast<std::size_t>(6 * c)];
      f.poses[static_cast<std::size_t>(c)].record = {v, 1.0f + c, 2.0f, 30.0f, 40.0f, 0.1f, 0.0f};
    }
  };
  for (Cs5Use use : {Cs5Use::Amplitudes, Cs5Use::Positions}) {
    Bench b(o, use);
    b.start();
    const std::vector<Frame> played = ag500Frames(0, 20);
    ASSERT_TRUE(b.playInLockStep(played));
    const std::vector<Frame> got = b.sink.frames();
    for (std::size_t i = 0; i < got.size(); ++i) {
      const Frame& f = got[i];
      EXPECT_EQ(f.kind, use == Cs5Use::Positions ? FrameKind::Poses : FrameKind::Amplitudes);
      EXPECT_EQ(f.sensors, 12);
      EXPECT_EQ(f.transmitters, 6);
      EXPECT_TRUE(sameFloats(f.amp.data(), played[i].amp.data(), 72));
      EXPECT_EQ(f.poses[3].record.x_mm, played[i].amp[18]);
      EXPECT_EQ(f.poses[3].record.y_mm, 4.0f);
      EXPECT_EQ(f.valid_mask, 0xFFFu);
    }
    EXPECT_EQ(b.client->device().frames, use == Cs5Use::Positions ? "poses" : "amplitudes");
  }
}

TEST(Cs5Source, Ag501LayoutsNeverYieldAmplitudeFrames) {
  for (const char* name : {"ag501-12", "ag501-16", "ag501-24"}) {
    const protocol::Cs5LayoutInfo& l = protocol::cs5LayoutInfo(*protocol::cs5LayoutByName(name));
    FakeDeviceOptions o;
    o.device_layout = name;
    Bench b(o, Cs5Use::Amplitudes);
    b.start();  // the layout is fixed: the client learns it from all-zero replies before any sample
    std::vector<Frame> played = poseFrames(l.sensors, 10, l.head_block);
    // And N x 9 amplitude frames (an AG50x .amp replay): still poses, with no position.
    for (Frame a : poseFrames(l.sensors, 5)) {
      a.kind = FrameKind::Amplitudes;
      a.seq += 10;
      played.push_back(a);
    }
    ASSERT_TRUE(b.playInLockStep(played)) << name;
    const std::vector<Frame> got = b.sink.frames();
    ASSERT_EQ(got.size(), played.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      const Frame& f = got[i];
      ASSERT_EQ(f.kind, FrameKind::Poses) << name;
      EXPECT_EQ(f.sensors, l.sensors);
      EXPECT_EQ(f.transmitters, 9);
      EXPECT_TRUE(sameFloats(f.amp.data(), played[i].amp.data(), static_cast<std::size_t>(9 * l.sensors)));
      EXPECT_EQ(f.has_head_poses, l.head_block);
      if (i < 10) {
        EXPECT_EQ(f.valid_mask, protocol::lowBits(l.sensors));
        EXPECT_EQ(std::memcmp(&f.poses[5].record, &played[i].poses[5].record, sizeof(protocol::PosRecord)), 0);
        if (l.head_block) {
          EXPECT_EQ(f.head_poses[5].x_mm, played[i].head_poses[5].x_mm);
        }
      } else {
        EXPECT_EQ(f.valid_mask, 0u) << "amplitudes alone give no position";
      }
    }
    const SourceDevice d = b.client->device();
    EXPECT_EQ(d.model, "AG501");
    EXPECT_EQ(d.frames, "poses");
    EXPECT_EQ(d.sensors, l.sensors);
    EXPECT_EQ(d.nominal_rate_hz, 250.0);
    EXPECT_EQ(b.client->counters().decode_errors, 0u);
  }
}

TEST(Cs5Source, ShowsTheSweepRecordingBitAndTheSweepNumber) {
  Bench b;
  b.start();
  ASSERT_TRUE(b.playInLockStep(ag500Frames(0, 3)));
  EXPECT_FALSE(b.client->device().sweep_recording);
  RawSocket control = RawSocket::connectTo(b.device->port());
  ASSERT_EQ(control.readLine(), std::optional<std::string>("200 Welcome"));
  control.send("simplestart\n");
  ASSERT_EQ(control.readLine(), std::optional<std::string>("200 Ok"));
  ASSERT_TRUE(b.playInLockStep(ag500Frames(3, 1)));
  Frame last = b.sink.frames().back();
  EXPECT_TRUE(last.device.sweep_recording);
  EXPECT_EQ(last.device.sweep_number, 1u);
  EXPECT_EQ(last.seq, 3u) << "the recording bit is not part of the counter";
  SourceDevice d = b.client->device();
  EXPECT_TRUE(d.sweep_recording);
  EXPECT_EQ(d.sweep_number, 1u);
  control.send("simplestart\n");
  ASSERT_EQ(control.readLine(), std::optional<std::string>("200 Ok"));
  ASSERT_TRUE(b.playInLockStep(ag500Frames(4, 1)));
  last = b.sink.frames().back();
  EXPECT_FALSE(last.device.sweep_recording);
  EXPECT_EQ(last.device.sweep_number, 1u);
  EXPECT_FALSE(b.client->device().sweep_recording);
}

TEST(Cs5Source, ReconnectsToANewDeviceOnTheSamePortAndCountsItsRestart) {
  auto first = std::make_unique<StepSource>();
  StepSource* step = first.get();
  std::unique_ptr<FakeDeviceServer> device = makeCs5FakeDevice(std::move(first), {});
  device->start();
  const std::uint16_t port = device->port();
  Cs5Source client(test::cs5ClientOptions(port));
  CollectingSink sink;
  client.start(sink);
  for (std::uint64_t k = 0; k < 10; ++k) {
    step->play(test::makeFrame(100 + k));
    ASSERT_TRUE(sink.waitForFrames(k + 1));
  }
  device.reset();  // the device goes away
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  FakeDeviceOptions again;
  again.port = port;
  auto second = std::make_unique<StepSource>();
  step = second.get();
  device = makeCs5FakeDevice(std::move(second), again);
  device->start();
  for (std::uint64_t k = 0; k < 10; ++k) {
    step->play(test::makeFrame(k));  // the restarted device counts from 0 again
    ASSERT_TRUE(sink.waitForFrames(11 + k)) << client.status().reason;
  }
  client.stop();
  const std::vector<Frame> got = sink.frames();
  ASSERT_EQ(got.size(), 20u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].seq, 100 + i) << "seq keeps increasing";
  EXPECT_EQ(got[10].device.counter, 0u);
  const SourceCounters c = client.counters();
  EXPECT_EQ(c.counter_resets, 1u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_GE(c.reconnects, 1u);
}

TEST(Cs5Source, ServesSeveralClientsAtOnce) {
  Bench b;
  Cs5Source second(test::cs5ClientOptions(b.device->port()));
  CollectingSink sink2;
  b.start();
  second.start(sink2);
  for (std::uint64_t k = 0; k < 30; ++k) {
    b.step->play(test::makeFrame(k));
    ASSERT_TRUE(b.sink.waitForFrames(k + 1));
    ASSERT_TRUE(sink2.waitForFrames(k + 1));
  }
  second.stop();
  EXPECT_EQ(second.counters().frames, 30u);
  EXPECT_EQ(b.client->counters().frames, 30u);
  EXPECT_EQ(b.device->stats().connections, 2u);
  EXPECT_EQ(b.device->stats().frames_sent, 30u) << "distinct samples served";
}

TEST(Cs5Source, ReplaysAnAmpSessionWithTheValuesOfTheFile) {
  test::TempDir dir;
  std::vector<Frame> file_frames;
  for (std::uint64_t s = 0; s < 240; ++s) file_frames.push_back(test::makeFrame(s));
  test::writeAg500Amp(dir / "session.amp", file_frames);
  ReplayOptions ro;
  ro.path = (dir / "session.amp").string();
  auto tee = std::make_unique<test::TeeSource>(std::make_unique<ReplaySource>(ro));
  test::TeeSource* played = tee.get();
  std::unique_ptr<FakeDeviceServer> device = makeCs5FakeDevice(std::move(tee), {});
  Cs5Source client(test::cs5ClientOptions(device->port()));
  CollectingSink sink;
  client.start(sink);
  const auto t0 = std::chrono::steady_clock::now();
  device->start();
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().seq == 239; },
                           std::chrono::seconds(20)));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SourceDevice d = client.device();
  client.stop();
  device->stop();
  const std::vector<Frame> got = sink.frames();
  const std::vector<Frame> want = played->played();
  ASSERT_EQ(want.size(), 240u);
  for (const Frame& f : got) {
    ASSERT_LT(f.seq, 240u);
    ASSERT_EQ(want[f.seq].seq, f.seq);
    ASSERT_TRUE(sameFloats(f.amp.data(), want[f.seq].amp.data(), 72)) << "seq " << f.seq;
  }
  const SourceCounters c = client.counters();
  // Every sample the client did not fetch is counted: the ~6 that pass while the first reply of
  // the connection waits out its 30 ms quiet period (the layout probe), and under load a sample
  // overwritten before a poll.
  EXPECT_EQ(c.frames + c.missing_frames, got.back().seq - got.front().seq + 1);
  EXPECT_GE(c.frames, 200u);
  EXPECT_EQ(c.decode_errors, 0u);
  std::cout << "[ cs5 ] replay: " << c.frames << " frames, " << c.missing_frames << " missed, " << c.repeats
            << " repeats, " << static_cast<double>(client.pollsSent()) / s << " polls/s, measured "
            << d.measured_rate_hz << " Hz\n";
  EXPECT_GT(d.measured_rate_hz, 100.0);
  EXPECT_LT(d.measured_rate_hz, 400.0);
}

TEST(Cs5Source, StreamsTheGreekAg501PoseSessionOfTheSharedData) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  ReplayOptions ro;
  ro.path = (test::sharedDataDir() / "ag501-greek/0021.pos").string();
  ro.speed = 2.0;
  auto tee = std::make_unique<test::TeeSource>(std::make_unique<ReplaySource>(ro));
  test::TeeSource* played = tee.get();
  std::unique_ptr<FakeDeviceServer> device = makeCs5FakeDevice(std::move(tee), {});
  Cs5Source client(test::cs5ClientOptions(device->port()));
  CollectingSink sink;
  client.start(sink);
  device->start();
  ASSERT_TRUE(sink.waitForFrames(100));
  const SourceDevice d = client.device();
  client.stop();
  device->stop();
  const std::vector<Frame> want = played->played();
  for (const Frame& f : sink.frames()) {
    ASSERT_LT(f.seq, want.size());
    const Frame& w = want[f.seq];
    ASSERT_EQ(f.kind, FrameKind::Poses);
    ASSERT_EQ(f.sensors, 16);
    EXPECT_EQ(f.valid_mask, w.valid_mask) << "seq " << f.seq;
    for (int c = 0; c < 16; ++c)
      ASSERT_EQ(std::memcmp(&f.poses[static_cast<std::size_t>(c)].record, &w.poses[static_cast<std::size_t>(c)].record,
                            sizeof(protocol::PosRecord)),
                0)
          << "seq " << f.seq << " sensor " << c;
  }
  EXPECT_EQ(d.model, "AG501");
  EXPECT_EQ(d.layout, "AG501 16 channels (1648-byte replies)");
  EXPECT_EQ(d.nominal_rate_hz, 250.0);
}

}  // namespace
}  // namespace emalive::drivers
