// The cs5 fake device as a raw TCP client sees it: the greeting, the text commands and their
// replies (docs in drivers/cs5/cs5_fake_device.hpp), `data` before and after the first sample,
// listening errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/cs5/cs5_fake_device.hpp"
#include "protocol/device/cs5_snapshot.hpp"
#include "tests/drivers/cs5/cs5_test_support.hpp"
#include "tests/drivers/driver_test_support.hpp"

namespace emalive::drivers {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using test::RawSocket;
using test::StepSource;

struct Device {
  explicit Device(FakeDeviceOptions o = {}) {
    auto s = std::make_unique<StepSource>();
    step = s.get();
    server = makeCs5FakeDevice(std::move(s), std::move(o));
    server->start();
  }
  StepSource* step;
  std::unique_ptr<FakeDeviceServer> server;
};

protocol::Cs5Snapshot readSnapshot(RawSocket& s, std::size_t size) {
  std::optional<std::string> b = s.readBytes(size);
  EXPECT_TRUE(b);
  if (!b) return {};
  return protocol::decodeCs5Snapshot(reinterpret_cast<const std::uint8_t*>(b->data()), b->size());
}

TEST(Cs5FakeDevice, AnswersTheCommandGrammar) {
  FakeDeviceOptions o;
  o.device_layout = "ag500";
  Device d(o);
  RawSocket s = RawSocket::connectTo(d.server->port());
  ASSERT_EQ(s.readLine(), std::optional<std::string>("200 Welcome"));

  s.send("sprepare\n");
  auto prep = s.readReply(true);
  ASSERT_TRUE(prep);
  EXPECT_EQ(prep->code, 200);
  EXPECT_EQ(prep->text, "rsPrepared");
  EXPECT_THAT(prep->lines, ElementsAre("200-rsPreparing", "200 rsPrepared"));

  s.send("sstart\r\n\n");  // CR LF, and an empty line (Opti-Speech sends one) that is ignored
  auto start = s.readReply(true);
  ASSERT_TRUE(start);
  EXPECT_EQ(start->code, 200);
  EXPECT_THAT(start->payload, ElementsAre("sweep 1"));
  s.send("sstart\n");
  auto twice = s.readReply(true);
  ASSERT_TRUE(twice);
  EXPECT_EQ(twice->code, 409);
  EXPECT_THAT(twice->text, HasSubstr("already recording"));
  s.send("sprepare\n");
  auto busy = s.readReply(true);
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->code, 409);

  s.send("sstop\n");
  auto stop = s.readReply(true);
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->code, 200);
  EXPECT_THAT(stop->payload, ElementsAre("sweep 1"));
  s.send("sstop\n");
  auto not_rec = s.readReply(true);
  ASSERT_TRUE(not_rec);
  EXPECT_EQ(not_rec->code, 409);
  EXPECT_THAT(not_rec->text, HasSubstr("rsOff"));

  s.send("  SimpleStart \n");
  EXPECT_EQ(s.readLine(), std::optional<std::string>("200 Ok"));
  s.send("bogus thing\n");
  auto unknown = s.readReply(false);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->code, 500);
  EXPECT_THAT(unknown->text, HasSubstr("unknown command 'bogus thing'"));

  // `data` before any sample: the fixed layout's size, all zeros (no sample yet).
  s.send("data\n");
  std::optional<std::string> zeros = s.readBytes(960);
  ASSERT_TRUE(zeros);
  EXPECT_EQ(*zeros, std::string(960, '\0'));
  d.step->play(test::makeFrame(41));
  // The sample shows once the store has it; poll until it does.
  protocol::Cs5Snapshot snap;
  for (int i = 0; i < 2000 && snap.counter != 41; ++i) {
    s.send("data\n");
    snap = readSnapshot(s, 960);
  }
  EXPECT_EQ(snap.counter, 41u);
  EXPECT_TRUE(snap.sweep_recording) << "simplestart started a recording";
  EXPECT_EQ(snap.sweep_number, 2u) << "sstart made sweep 1, simplestart sweep 2";
  EXPECT_EQ(snap.data_s[5], test::makeFrame(41).amp[5]);

  s.send("exit\n");
  EXPECT_EQ(s.readLine(), std::optional<std::string>("200 Bye"));
  EXPECT_TRUE(s.closedByPeer());
  const FakeDeviceStats st = d.server->stats();
  EXPECT_EQ(st.connections, 1u);
  EXPECT_GE(st.commands, 11u);  // 10 commands and at least 1 `data` after the sample
  EXPECT_EQ(st.frames_sent, 1u);
}

TEST(Cs5FakeDevice, DataWaitsForTheFirstFrameWhenTheLayoutComesFromIt) {
  Device d;
  RawSocket s = RawSocket::connectTo(d.server->port());
  ASSERT_EQ(s.readLine(), std::optional<std::string>("200 Welcome"));
  s.send("data\nsimplestart\n");
  // Nothing yet: neither the reply nor the reply to the command after it.
  EXPECT_FALSE(s.readBytes(1, std::chrono::milliseconds(100)));
  protocol::Frame f = protocol::Frame::posesFrame(14);
  f.seq = 3;
  f.poses[13].record = {1, 2, 3, 4, 5, 6, 7};
  d.step->play(f);
  const protocol::Cs5Snapshot snap = readSnapshot(s, 1648);  // 14 sensors: the 16-channel layout
  EXPECT_EQ(snap.layout, protocol::Cs5Layout::Ag501x16);
  EXPECT_EQ(snap.counter, 3u);
  EXPECT_EQ(snap.pos[13].z_mm, 3.0f);
  EXPECT_TRUE(std::isnan(snap.pos[14].x_mm)) << "sensors the session does not have";
  EXPECT_EQ(s.readLine(), std::optional<std::string>("200 Ok"));
}

TEST(Cs5FakeDevice, ChoosesTheSmallestLayoutThatHoldsTheSession) {
  EXPECT_EQ(cs5LayoutForFrame(test::makeFrame(0)), protocol::Cs5Layout::Ag500);
  EXPECT_EQ(cs5LayoutForFrame(protocol::Frame::posesFrame(12)), protocol::Cs5Layout::Ag501x12);
  EXPECT_EQ(cs5LayoutForFrame(protocol::Frame::posesFrame(16)), protocol::Cs5Layout::Ag501x16);
  EXPECT_EQ(cs5LayoutForFrame(protocol::Frame::posesFrame(17)), protocol::Cs5Layout::Ag501x24);
  protocol::Frame amp9;
  amp9.sensors = 16;
  amp9.transmitters = 9;
  EXPECT_EQ(cs5LayoutForFrame(amp9), protocol::Cs5Layout::Ag501x16);
}

TEST(Cs5FakeDevice, AnOverlongLineIsAnsweredAndTheConnectionClosed) {
  Device d;
  RawSocket s = RawSocket::connectTo(d.server->port());
  ASSERT_EQ(s.readLine(), std::optional<std::string>("200 Welcome"));
  s.send(std::string(5000, 'x'));
  EXPECT_EQ(s.readLine(), std::optional<std::string>("500 line too long"));
  EXPECT_TRUE(s.closedByPeer());
}

TEST(Cs5FakeDevice, CannotListenTwiceOnOnePortAndSaysWhere) {
  Device d;
  FakeDeviceOptions o;
  o.port = d.server->port();
  try {
    makeCs5FakeDevice(std::make_unique<StepSource>(), o);
    FAIL() << "a second server on the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("127.0.0.1:" + std::to_string(o.port)));
  }
  FakeDeviceOptions bad;
  bad.device_layout = "ag502";
  EXPECT_THROW(makeCs5FakeDevice(std::make_unique<StepSource>(), bad), std::runtime_error);
  FakeDeviceOptions nowhere;
  nowhere.listen_address = "256.1.1.1";
  EXPECT_THROW(makeCs5FakeDevice(std::make_unique<StepSource>(), nowhere), std::runtime_error);
}

TEST(Cs5FakeDevice, StopsWhileClientsAreConnectedAndWaiting) {
  Device d;
  RawSocket a = RawSocket::connectTo(d.server->port());
  RawSocket b = RawSocket::connectTo(d.server->port());
  ASSERT_EQ(a.readLine(), std::optional<std::string>("200 Welcome"));
  ASSERT_EQ(b.readLine(), std::optional<std::string>("200 Welcome"));
  a.send("data\n");  // waits for a first frame that never comes
  d.server->stop();
  EXPECT_TRUE(a.closedByPeer());
  EXPECT_TRUE(b.closedByPeer());
  d.server->stop();  // idempotent
}

}  // namespace
}  // namespace emalive::drivers
