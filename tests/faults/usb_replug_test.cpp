// Fault injection: the USB device (scripted under umockdev) is unplugged and plugged back in
// while the daemon streams and records. The source must report disconnected, then streaming, and
// count one reconnect; the recording goes on with the gap listed (missing frames counted, none
// silently lost); the daemon keeps serving HTTP throughout. Rows for faults.tsv when
// EMALIVE_RELIABILITY_DIR is set.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "protocol/link/link_encoder.hpp"
#include "server/daemon/daemon.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/mock_usb_device.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

using test::MockUsbDevice;

// Passes the frame through without solving (the amplitudes are synthetic test patterns).
class NullProcessor : public FrameProcessor {
 public:
  void process(const protocol::Frame&, PipelineFrame& out) override {
    out.poses.assign(protocol::kAg500Channels, PipelinePose{});
  }
  int channels() const override { return protocol::kAg500Channels; }
};

std::vector<std::uint8_t> encodeRange(std::uint64_t first, std::uint64_t count) {
  std::vector<std::uint8_t> out;
  for (std::uint64_t s = first; s < first + count; ++s) protocol::link::appendFrame(test::makeFrame(s), out);
  return out;
}

// The HTTP status code of GET target (0 if no answer).
int httpGet(std::uint16_t port, const std::string& target) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return 0;
  }
  const std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  [[maybe_unused]] ssize_t w = ::write(fd, req.data(), req.size());
  char buf[64] = {};
  ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  return n > 12 ? std::atoi(buf + 9) : 0;
}

void row(const std::string& tried, bool held, const std::string& figures) {
  const char* dir = std::getenv("EMALIVE_RELIABILITY_DIR");
  if (!dir || !*dir) return;
  std::filesystem::create_directories(dir);
  std::ofstream(std::filesystem::path(dir) / "faults.tsv", std::ios::app)
      << "device unplug/replug (USB, umockdev)\t" << tried << "\t" << (held ? "yes" : "no") << "\t" << figures << "\n";
}

template <typename Pred>
bool waitUntil(Pred pred) {  // a hang guard, not a speed check
  for (int i = 0; i < 1500 && !pred(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return pred();
}

class UsbReplug : public ::testing::Test {
 protected:
  void SetUp() override {
    testbed_ = umockdev_testbed_new();
    ASSERT_NE(testbed_, nullptr);
    ASSERT_TRUE(umockdev_in_mock_environment()) << "libumockdev-preload is not active";
  }
  void TearDown() override { g_clear_object(&testbed_); }
  UMockdevTestbed* testbed_ = nullptr;
};

TEST_F(UsbReplug, DaemonReportsReconnectsRecordsTheGapAndKeepsServing) {
  test::TempDir dir;
  auto first = std::make_unique<MockUsbDevice>(testbed_, 1, "EMA0001");
  first->plug();

  DaemonConfig c;
  c.source = "usb:1209:ea50?poll_ms=20&size=4096";
  c.http.port = 0;
  c.rig = "";
  c.pipeline.coordinates = Coordinates::Autokal;
  c.recording.dir = (dir.path() / "rec").string();
  c.recording.start = true;
  c.recording.sync_interval_ms = 100;
  Daemon daemon(c, std::make_unique<NullProcessor>());
  daemon.start();
  const auto frames = [&] { return daemon.status()["source"]["counters"]["frames"].get<std::uint64_t>(); };
  const auto state = [&] { return daemon.status()["source"]["state"].get<std::string>(); };

  first->send(encodeRange(0, 200));
  ASSERT_TRUE(waitUntil([&] { return frames() >= 200; }));
  first->unplug();
  ASSERT_TRUE(waitUntil([&] { return state() == "disconnected"; }));
  const int health_unplugged = httpGet(daemon.port(), "/healthz");

  MockUsbDevice second(testbed_, 2, "EMA0001");  // back, on another bus address
  second.plug();
  second.send(encodeRange(210, 200));  // 200..209 were sent while the cable was out
  ASSERT_TRUE(waitUntil([&] { return frames() >= 400; }));
  ASSERT_TRUE(waitUntil([&] { return daemon.framesProcessed() >= 400; }));
  const nlohmann::json st = daemon.status();
  const int health_back = httpGet(daemon.port(), "/healthz");
  const int session_back = httpGet(daemon.port(), "/api/session");
  daemon.stop();

  const auto& counters = st["source"]["counters"];
  const bool states_ok = st["source"]["state"] == "streaming";
  EXPECT_TRUE(states_ok) << st.dump();
  EXPECT_EQ(counters["reconnects"], 1);
  EXPECT_EQ(counters["gaps"], 1);
  row("unplugged mid-stream, replugged on another bus address: disconnected then streaming, one reconnect",
      states_ok && counters["reconnects"] == 1, "reconnects " + counters["reconnects"].dump() + ", gaps " + counters["gaps"].dump());
  // While the device is out the daemon says so (503 with the reason); back: 200.
  EXPECT_EQ(health_unplugged, 503);
  EXPECT_EQ(health_back, 200);
  EXPECT_EQ(session_back, 200);
  row("serve keeps serving across the replug (/healthz, /api/session)",
      health_unplugged == 503 && health_back == 200 && session_back == 200,
      "/healthz " + std::to_string(health_unplugged) + " unplugged, " + std::to_string(health_back) + " back");

  const auto side_path = dir.path() / "rec" / "0001.json";
  nlohmann::json side = nlohmann::json::parse(std::ifstream(side_path));
  std::vector<char> amp = test::readBytes(dir.path() / "rec" / "0001.amp");
  ASSERT_EQ(amp.size(), 400u * 288u);
  EXPECT_EQ(side["complete"], true);
  EXPECT_EQ(side["frames"], 400);
  ASSERT_EQ(side["gaps"].size(), 1u) << side["gaps"].dump();
  const auto& gap = side["gaps"][0];
  EXPECT_EQ(gap["sample"], 200);
  EXPECT_EQ(gap["after_seq"], 199);
  EXPECT_EQ(gap["next_seq"], 210);
  EXPECT_EQ(gap["missing"], 10);
  std::size_t wrong = 0;
  for (std::uint64_t i = 0; i < 400; ++i) {
    const std::uint64_t seq = i < 200 ? i : i + 10;
    if (std::memcmp(amp.data() + i * 288, test::makeFrame(seq).amp.data(), 288) != 0) ++wrong;
  }
  EXPECT_EQ(wrong, 0u);
  bool disconnected_logged = false;
  for (const auto& e : side["status_events"]) disconnected_logged |= e["state"] == "disconnected";
  EXPECT_TRUE(disconnected_logged);
  row("recording continues across the USB replug, the gap listed with its missing frames",
      wrong == 0 && gap["missing"] == 10 && side["frames"] == 400,
      "400 samples, gap after seq 199 -> 210 (10 missing), " + std::to_string(wrong) + " samples differ");
}

}  // namespace
}  // namespace emalive::server
