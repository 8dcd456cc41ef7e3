// The RTC3D client against the simulated NDI Wave's faults, over loopback TCP: what the device
// did (FakeDeviceStats) must be exactly what the client counted, and no fault may let a wrong
// value through or hang the client.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/rtc3d/rtc3d_fake_device.hpp"
#include "drivers/rtc3d/rtc3d_source.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/rtc3d/rtc3d_test_support.hpp"

namespace emalive::drivers {
namespace {

using test::CollectingSink;
using test::DeferredSource;
using test::loopbackOptions;
using test::ScriptedPoseSource;

constexpr double kRate = 400.0;

struct FaultRig {
  // hold_from > 0: frames from there on wait for play() (see reconnectAndPlayTheRest).
  FaultRig(std::uint64_t frames, double speed, const FakeDeviceFaults& faults, int sensors = 4, std::uint64_t hold_from = 0)
      : sensors(sensors), frames(frames) {
    auto script = std::make_unique<ScriptedPoseSource>(sensors, kRate, speed, frames);
    script_source = script.get();
    if (hold_from > 0) script->holdFrom(hold_from);
    auto d = std::make_unique<DeferredSource>(std::move(script));
    deferred = d.get();
    FakeDeviceOptions o;
    o.faults = faults;
    fake = std::make_unique<Rtc3dFakeDevice>(std::move(d), o);
    fake->start();
    src = std::make_unique<Rtc3dSource>(loopbackOptions(fake->port()));
    src->start(sink);
    EXPECT_TRUE(fake->waitForCommand("streamframes", std::chrono::seconds(10)));
    deferred->release();
  }
  // After a fault that ends the connection: waits until the client is back and streaming, then
  // lets the held frames play, and waits for the last one.
  bool reconnectAndPlayTheRest() {
    if (!fake->waitForCommand("streamframes", std::chrono::seconds(10), 2)) return false;
    script_source->allowUpTo(frames);
    return waitForCounter(static_cast<std::uint32_t>(frames - 1));
  }
  bool waitForCounter(std::uint32_t counter) {
    return sink.waitFor([counter](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == counter; });
  }
  // Every delivered frame carries the values played under its frame number (minus `offset`
  // for counter jumps): no fault lets garbage through.
  void expectOnlyPlayedValues(std::uint32_t jump_every = 0, std::uint32_t jump = 0) {
    for (const protocol::Frame& f : sink.frames()) {
      std::uint64_t seq = f.device.counter;
      if (jump_every) {
        // frame number = seq + jump * (jumps at or before this seq)
        std::uint64_t s = seq;
        while (s + jump * ((s + 1) / jump_every) > seq) --s;
        seq = s;
      }
      const protocol::Frame played = test::scriptedPoseFrame(seq, sensors, kRate);
      for (int i = 0; i < sensors; ++i) {
        if (!f.channelValid(i)) {
          EXPECT_TRUE(std::isnan(f.poses[static_cast<std::size_t>(i)].record.x_mm));
          continue;
        }
        ASSERT_TRUE(played.channelValid(i)) << "frame " << f.device.counter << " sensor " << i;
        ASSERT_EQ(f.poses[static_cast<std::size_t>(i)].record.x_mm, played.poses[static_cast<std::size_t>(i)].record.x_mm)
            << "frame " << f.device.counter << " sensor " << i;
      }
    }
  }
  int sensors;
  std::uint64_t frames;
  ScriptedPoseSource* script_source = nullptr;
  DeferredSource* deferred = nullptr;
  std::unique_ptr<Rtc3dFakeDevice> fake;
  CollectingSink sink;
  std::unique_ptr<Rtc3dSource> src;
};

TEST(Rtc3dFaults, MissingToolsArriveInvalidAndNeverAsGarbage) {
  FakeDeviceFaults f;
  f.missing_tool_p = 0.2;
  FaultRig rig(300, 10, f);
  ASSERT_TRUE(rig.waitForCounter(299));
  rig.src->stop();
  std::uint64_t invalid = 0, invalid_played = 0;
  for (const protocol::Frame& fr : rig.sink.frames()) {
    const protocol::Frame played = test::scriptedPoseFrame(fr.device.counter, rig.sensors, kRate);
    for (int i = 0; i < rig.sensors; ++i) {
      invalid += !fr.channelValid(i);
      invalid_played += !played.channelValid(i);
    }
  }
  rig.expectOnlyPlayedValues();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_GT(st.missing_items, 100u);
  // Items the fault made missing are counted; an item already invalid may be hit again.
  EXPECT_GE(invalid, st.missing_items);
  EXPECT_LE(invalid, st.missing_items + invalid_played);
  EXPECT_GE(invalid, invalid_played);
  EXPECT_EQ(rig.src->counters().frames, 300u);
  EXPECT_EQ(rig.src->counters().decode_errors, 0u);
}

TEST(Rtc3dFaults, CounterJumpsGiveExactlyTheExpectedGaps) {
  FakeDeviceFaults f;
  f.counter_jump_every_s = 0.1;  // every 40 frames
  f.counter_jump = 5;
  FaultRig rig(400, 10, f);
  ASSERT_TRUE(rig.waitForCounter(399 + 10 * 5));
  rig.src->stop();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.counter_jumps, 10u);
  EXPECT_EQ(st.frames_skipped_by_jumps, 50u);
  const SourceCounters c = rig.src->counters();
  EXPECT_EQ(c.frames, 400u);
  EXPECT_EQ(c.gaps, st.counter_jumps);
  EXPECT_EQ(c.missing_frames, st.frames_skipped_by_jumps);
  rig.expectOnlyPlayedValues(40, 5);
}

TEST(Rtc3dFaults, AWrongSizedComponentIsACountedErrorAndSkipped) {
  FakeDeviceFaults f;
  f.wrong_size_every_s = 0.25;  // frames 100, 200, 300
  FaultRig rig(350, 10, f);
  ASSERT_TRUE(rig.waitForCounter(349));
  rig.src->stop();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.wrong_sized, 3u);
  const SourceCounters c = rig.src->counters();
  EXPECT_EQ(c.decode_errors, st.wrong_sized);
  EXPECT_EQ(c.frames, st.frames_sent);
  EXPECT_EQ(c.frames, 347u);
  EXPECT_EQ(c.missing_frames, 3u);  // the skipped frames' numbers
  EXPECT_EQ(c.reconnects, 0u);
  rig.expectOnlyPlayedValues();
}

TEST(Rtc3dFaults, AnOversizedPacketIsACountedErrorFollowedByAReconnect) {
  FakeDeviceFaults f;
  f.oversize_every_s = 0.5;  // frame 200 (seq 199); frames from 250 wait until the client is back
  FaultRig rig(300, 4, f, 4, 250);
  ASSERT_TRUE(rig.reconnectAndPlayTheRest());
  rig.src->stop();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.oversized, 1u);
  const SourceCounters c = rig.src->counters();
  EXPECT_EQ(c.decode_errors, 1u);
  EXPECT_EQ(c.reconnects, 1u);
  EXPECT_EQ(st.connections, 2u);
  rig.expectOnlyPlayedValues();
  bool named = false;
  for (const auto& s : rig.sink.statuses()) named = named || s.reason.find("size 50001") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Rtc3dFaults, ATruncatedPacketIsACountedErrorFollowedByAReconnect) {
  FakeDeviceFaults f;
  f.truncate_every_s = 0.5;
  FaultRig rig(300, 4, f, 4, 250);
  ASSERT_TRUE(rig.reconnectAndPlayTheRest());
  rig.src->stop();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.truncated, 1u);
  const SourceCounters c = rig.src->counters();
  EXPECT_EQ(c.decode_errors, 1u);  // the half packet
  EXPECT_EQ(c.reconnects, 1u);
  rig.expectOnlyPlayedValues();
}

TEST(Rtc3dFaults, DroppedConnectionsAreReconnected) {
  FakeDeviceFaults f;
  f.drop_connection_every_s = 0.5;
  FaultRig rig(300, 4, f, 4, 250);
  ASSERT_TRUE(rig.reconnectAndPlayTheRest());
  rig.src->stop();
  const FakeDeviceStats st = rig.fake->stats();
  EXPECT_EQ(st.dropped_connections, 1u);
  EXPECT_EQ(rig.src->counters().reconnects, 1u);
  EXPECT_EQ(rig.src->counters().decode_errors, 0u);
  // 0..198, then 250..299: frame 199 was due when the connection was closed, 200..249 played
  // while the client was away.
  EXPECT_EQ(rig.src->counters().frames, 249u);
  rig.expectOnlyPlayedValues();
}

TEST(Rtc3dFaults, AStallDelaysFramesWithoutLosingAny) {
  FakeDeviceFaults f;
  f.stall_ms = 300;
  f.stall_every_s = 0.25;  // frame 100; the frames due meanwhile follow after the stall
  FaultRig rig(300, 4, f);
  ASSERT_TRUE(rig.waitForCounter(299));
  rig.src->stop();
  EXPECT_EQ(rig.fake->stats().stalls, 1u);
  const SourceCounters c = rig.src->counters();
  EXPECT_EQ(c.frames, 300u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.stalls, 1u);  // the client's stall_ms is 150
  EXPECT_EQ(c.reconnects, 0u);
  const auto frames = rig.sink.frames();
  for (std::size_t k = 0; k < frames.size(); ++k) ASSERT_EQ(frames[k].device.counter, k);
}

}  // namespace
}  // namespace emalive::drivers
