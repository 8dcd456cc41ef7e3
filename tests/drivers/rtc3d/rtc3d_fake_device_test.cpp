// The simulated NDI Wave on its own, driven by a raw TCP client: what it answers to each
// command, byte orders, decimation, amplitude sessions, several clients, binding errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/replay/replay_source.hpp"
#include "drivers/rtc3d/rtc3d_fake_device.hpp"
#include "drivers/rtc3d/rtc3d_source.hpp"
#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/rtc3d/rtc3d_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::drivers {
namespace {

using ::testing::HasSubstr;
using test::CollectingSink;
using test::DeferredSource;
using test::RawClient;
using test::ScriptedPoseSource;
namespace rtc3d = protocol::rtc3d;
using rtc3d::PacketType;

rtc3d::DataFrame decode(const test::RawPacket& p, rtc3d::ByteOrder o) {
  EXPECT_EQ(p.type, static_cast<std::uint32_t>(PacketType::DataFrame));
  return rtc3d::decodeDataFrame(p.payload.data(), p.payload.size(), o);
}

TEST(Rtc3dFakeDevice, AnswersEachCommandAsDocumented) {
  auto d = std::make_unique<DeferredSource>(std::make_unique<ScriptedPoseSource>(3, 400.0, 10.0, 400, std::vector<std::string>{"A", "B"}));
  DeferredSource* deferred = d.get();
  Rtc3dFakeDevice fake(std::move(d), FakeDeviceOptions{});
  fake.start();
  RawClient c(fake.port());
  c.command("Version 1.0");  // nothing back: the next packet answers the next command
  c.command("SendParameters All");
  auto p = c.read();
  ASSERT_TRUE(p);
  ASSERT_EQ(p->type, static_cast<std::uint32_t>(PacketType::Xml));
  EXPECT_EQ(p->payload.back(), 0);  // NUL-terminated, as NDI's client sends text
  const rtc3d::Parameters params = rtc3d::parseParametersXml(p->text());
  EXPECT_THAT(params.tool_labels, ::testing::ElementsAre("A", "B", "Sensor3"));
  ASSERT_TRUE(params.frequency_hz);
  EXPECT_DOUBLE_EQ(*params.frequency_hz, 400.0);
  EXPECT_EQ(params.port, fake.port());

  const std::pair<const char*, const char*> errors[] = {
      {"Hello there", "Error-Unknown command: Hello there"},
      {"SetByteOrder Sideways", "Error-SetByteOrder needs BigEndian or LittleEndian"},
      {"StreamFrames AllFrames 3D", "Error-StreamFrames: this device streams 6D only"},
      {"StreamFrames Sometimes", "Error-StreamFrames: unknown StreamFrames parameter 'Sometimes'"},
  };
  for (const auto& e : errors) {
    c.command(e.first);
    p = c.read();
    ASSERT_TRUE(p);
    EXPECT_EQ(p->type, static_cast<std::uint32_t>(PacketType::Error)) << e.first;
    EXPECT_THAT(p->text(), HasSubstr(e.second));
  }
  test::writeAll(c.fd(), rtc3d::encodeTextPacket(PacketType::Xml, "<x/>"));
  p = c.read();
  ASSERT_TRUE(p);
  EXPECT_THAT(p->text(), HasSubstr("Error-Wrong packet type"));

  c.command("SendCurrentFrame");  // nothing played yet
  p = c.read();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->type, static_cast<std::uint32_t>(PacketType::NoData));
  EXPECT_TRUE(p->payload.empty());

  c.command("streamframes frequencydivisor:4 6d");
  c.command("SendParameters All");  // answered once the command before it has taken effect
  ASSERT_TRUE(c.readType(PacketType::Xml));
  deferred->release();
  for (std::uint32_t k = 0; k < 5; ++k) {
    p = c.readType(PacketType::DataFrame);
    ASSERT_TRUE(p);
    const rtc3d::DataFrame df = decode(*p, rtc3d::ByteOrder::BigEndian);
    ASSERT_EQ(df.components.size(), 1u);
    EXPECT_EQ(df.components[0].frame_number, 4 * k);
    EXPECT_EQ(df.components[0].timestamp_us, 10000u * k);
    EXPECT_EQ(df.components[0].tools.size(), 3u);
  }
  c.command("SetByteOrder LittleEndian");
  c.command("StreamFrames Stop");
  c.command("SendCurrentFrame");
  // Data frames already on the way may come first; the current frame is little-endian.
  for (;;) {
    p = c.readType(PacketType::DataFrame);
    ASSERT_TRUE(p);
    if (rtc3d::loadU32(p->payload.data(), rtc3d::ByteOrder::LittleEndian) == 1) break;
  }
  const rtc3d::DataFrame cur = decode(*p, rtc3d::ByteOrder::LittleEndian);
  EXPECT_EQ(cur.components[0].tools.size(), 3u);
  c.command("Bye");
  p = c.readType(PacketType::Command);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->text(), "Bye");
  EXPECT_TRUE(test::waitForClose(c.fd()));
  EXPECT_EQ(fake.stats().commands, 13u);
}

TEST(Rtc3dFakeDevice, AmplitudeFramesAreSentAsTheSolversPosesOrAsMissingTools) {
  test::TempDir dir;
  std::vector<protocol::Frame> amps;
  for (std::uint64_t s = 0; s < 30; ++s) amps.push_back(test::makeFrame(s));
  test::writeAg500Amp(dir / "s.amp", amps);
  for (bool with_solver : {true, false}) {
    ReplayOptions ro;
    ro.path = (dir / "s.amp").string();
    ro.speed = 10;
    auto d = std::make_unique<DeferredSource>(std::make_unique<ReplaySource>(ro));
    DeferredSource* deferred = d.get();
    FakeDeviceOptions o;
    if (with_solver)
      o.solve_poses = [](protocol::Frame& f) {
        for (int i = 0; i < 12; ++i)
          f.poses[static_cast<std::size_t>(i)].record = {float(f.seq), float(i), 1, 0, 90, 0.5f, 0};
        f.poses[3].record.x_mm = std::numeric_limits<float>::quiet_NaN();  // no solution for sensor 3
      };
    Rtc3dFakeDevice fake(std::move(d), o);
    fake.start();
    Rtc3dSource src(test::loopbackOptions(fake.port()));
    CollectingSink sink;
    src.start(sink);
    ASSERT_TRUE(fake.waitForCommand("streamframes", std::chrono::seconds(10)));
    deferred->release();
    ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == 29; }));
    src.stop();
    for (const protocol::Frame& f : sink.frames()) {
      ASSERT_EQ(f.sensors, 12);
      if (!with_solver) {
        EXPECT_EQ(f.valid_mask, 0u);
        continue;
      }
      EXPECT_EQ(f.valid_mask, 0xFFFu & ~(1u << 3));
      EXPECT_EQ(f.poses[5].record.x_mm, float(f.device.counter));
      EXPECT_EQ(f.poses[5].record.y_mm, 5.0f);
      EXPECT_NEAR(f.poses[5].record.theta_deg, 90.0, 1e-3);
    }
  }
}

TEST(Rtc3dFakeDevice, WithStartWithFirstClientTheSourcePlaysFromItsStartForTheFirstStreamFrames) {
  FakeDeviceOptions o;
  o.start_with_first_client = true;
  Rtc3dFakeDevice fake(std::make_unique<ScriptedPoseSource>(2, 400.0, 10.0, 50), o);
  fake.start();
  EXPECT_FALSE(fake.finished());
  Rtc3dSource src(test::loopbackOptions(fake.port()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == 49; }));
  src.stop();
  EXPECT_EQ(sink.frames().size(), 50u);
  EXPECT_EQ(sink.frames().front().device.counter, 0u);
  EXPECT_EQ(fake.stats().frames_played, 50u);
}

TEST(Rtc3dFakeDevice, StopsCleanlyWhenTheSourceNeverStarted) {
  FakeDeviceOptions o;
  o.start_with_first_client = true;
  Rtc3dFakeDevice fake(std::make_unique<ScriptedPoseSource>(2, 400.0, 1.0, 50), o);
  fake.start();
  RawClient c(fake.port());
  c.command("SendParameters All");
  ASSERT_TRUE(c.readType(PacketType::Xml));
  fake.stop();
  EXPECT_TRUE(test::waitForClose(c.fd()));
  EXPECT_EQ(fake.stats().frames_played, 0u);
}

TEST(Rtc3dFakeDevice, ServesSeveralClientsAtOnce) {
  auto d = std::make_unique<DeferredSource>(std::make_unique<ScriptedPoseSource>(2, 400.0, 10.0, 100));
  DeferredSource* deferred = d.get();
  Rtc3dFakeDevice fake(std::move(d), FakeDeviceOptions{});
  fake.start();
  Rtc3dSource a(test::loopbackOptions(fake.port())), b(test::loopbackOptions(fake.port()));
  CollectingSink sa, sb;
  a.start(sa);
  b.start(sb);
  ASSERT_TRUE(fake.waitForCommand("streamframes", std::chrono::seconds(10), 2));  // both asked for frames
  deferred->release();
  auto last = [](const auto& f, const auto&) { return !f.empty() && f.back().device.counter == 99; };
  ASSERT_TRUE(sa.waitFor(last));
  ASSERT_TRUE(sb.waitFor(last));
  a.stop();
  b.stop();
  EXPECT_EQ(sa.frames().size(), 100u);
  EXPECT_EQ(sb.frames().size(), 100u);
  EXPECT_EQ(fake.stats().frames_sent, 200u);
  EXPECT_EQ(fake.stats().connections, 2u);
}

TEST(Rtc3dFakeDevice, AnAddressThatCannotBeBoundIsAnErrorNamingIt) {
  Rtc3dFakeDevice first(std::make_unique<ScriptedPoseSource>(1, 400.0, 1.0, 1), FakeDeviceOptions{});
  FakeDeviceOptions o;
  o.port = first.port();
  try {
    Rtc3dFakeDevice second(std::make_unique<ScriptedPoseSource>(1, 400.0, 1.0, 1), o);
    FAIL() << "bound twice";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("127.0.0.1:" + std::to_string(first.port())));
  }
  o.listen_address = "not-an-address";
  o.port = 0;
  EXPECT_THROW(Rtc3dFakeDevice(std::make_unique<ScriptedPoseSource>(1, 400.0, 1.0, 1), o), std::runtime_error);
}

}  // namespace
}  // namespace emalive::drivers
