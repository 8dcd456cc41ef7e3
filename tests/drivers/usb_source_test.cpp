// The USB source against libusb running on a scripted device under umockdev (as libusb's own
// tests/umockdev.c does): the test plays the device side of usbfs (URB submit, reap, discard),
// so libusb's real Linux backend, our async bulk IN transfers and the reconnect logic run
// unchanged. Linked with libumockdev-preload (--no-as-needed), so it runs without a wrapper,
// unprivileged or as root.
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <linux/usbdevice_fs.h>
#include <umockdev.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <deque>
#include <mutex>

#include "drivers/usb/usb_source.hpp"
#include "protocol/link/link_encoder.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/mock_usb_device.hpp"

namespace emalive::drivers {
namespace {

using test::CollectingSink;
using test::makeFrame;

using test::kPid;
using test::kVid;
using test::MockUsbDevice;

class UsbSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testbed_ = umockdev_testbed_new();
    ASSERT_NE(testbed_, nullptr);
  }
  void TearDown() override { g_clear_object(&testbed_); }
  UMockdevTestbed* testbed_ = nullptr;
};

std::vector<std::uint8_t> encodeRange(std::uint64_t first, std::uint64_t count) {
  std::vector<std::uint8_t> out;
  for (std::uint64_t s = first; s < first + count; ++s) protocol::link::appendFrame(makeFrame(s), out);
  return out;
}

UsbOptions options(const std::string& serial = {}) {
  UsbOptions o;
  o.vid = kVid;
  o.pid = kPid;
  o.serial = serial;
  o.poll_ms = 20;
  o.transfer_size = 4096;
  return o;
}

TEST_F(UsbSourceTest, StreamsFramesWithSeveralBulkTransfersInFlight) {
  ASSERT_TRUE(umockdev_in_mock_environment()) << "libumockdev-preload is not active";
  MockUsbDevice dev(testbed_, 1, "EMA0001");
  dev.plug();
  UsbSource src(options("EMA0001"));
  CollectingSink sink;
  src.start(sink);
  dev.send(encodeRange(0, 300));
  ASSERT_TRUE(sink.waitForFrames(300));
  src.stop();
  auto got = sink.frames();
  for (std::uint64_t k = 0; k < 300; ++k) {
    ASSERT_EQ(got[k].seq, k);
    ASSERT_EQ(std::memcmp(got[k].amp.data(), makeFrame(k).amp.data(), 288), 0);
  }
  EXPECT_EQ(dev.maxInFlight(), 4u);
  EXPECT_TRUE(dev.claimed());
  EXPECT_EQ(src.counters().crc_errors, 0u);
  EXPECT_EQ(src.counters().bytes_received, 300u * protocol::link::kFrameSize);
}

TEST_F(UsbSourceTest, IgnoresADeviceWithAnotherSerialNumber) {
  MockUsbDevice dev(testbed_, 1, "OTHER");
  dev.plug();
  UsbSource src(options("EMA0001"));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  EXPECT_NE(src.status().reason.find("stopped"), std::string::npos);
  bool named = false;
  for (const auto& s : sink.statuses())
    if (s.reason.find("serial 'EMA0001'") != std::string::npos) named = true;
  EXPECT_TRUE(named);
  EXPECT_FALSE(dev.claimed());
}

TEST_F(UsbSourceTest, SurvivesADisconnectMidStreamAndReconnects) {
  auto first = std::make_unique<MockUsbDevice>(testbed_, 1, "EMA0001");
  first->plug();
  UsbSource src(options());
  CollectingSink sink;
  src.start(sink);
  first->send(encodeRange(0, 50));
  ASSERT_TRUE(sink.waitForFrames(50));
  first->send(encodeRange(50, 1));
  std::vector<std::uint8_t> half = encodeRange(51, 1);
  half.resize(100);  // the cable is pulled in the middle of frame 51
  first->send(half);
  ASSERT_TRUE(sink.waitForFrames(51));
  first->unplug();
  ASSERT_TRUE(sink.waitFor([](const auto&, const auto& st) {
    for (const auto& s : st)
      if (s.state == SourceState::Disconnected && s.reason.find("NO_DEVICE") != std::string::npos) return true;
    return false;
  }));
  // The same device comes back (on another bus address) and goes on counting.
  MockUsbDevice second(testbed_, 2, "EMA0001");
  second.plug();
  second.send(encodeRange(60, 40));
  ASSERT_TRUE(sink.waitFor([](const auto& f, const auto&) { return !f.empty() && f.back().seq == 99; }));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 91u);
  for (std::uint64_t k = 0; k < 51; ++k) EXPECT_EQ(got[k].seq, k);
  for (std::uint64_t k = 51; k < 91; ++k) EXPECT_EQ(got[k].seq, k + 9);
  SourceCounters c = src.counters();
  EXPECT_EQ(c.reconnects, 1u);
  EXPECT_EQ(c.missing_frames, 9u);  // 51..59: the half frame and the ones sent while unplugged
  EXPECT_EQ(c.gaps, 1u);
}

TEST_F(UsbSourceTest, StopsPromptlyWhileNoDeviceIsPresent) {
  UsbSource src(options());
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  EXPECT_EQ(sink.frames().size(), 0u);
}

}  // namespace
}  // namespace emalive::drivers
