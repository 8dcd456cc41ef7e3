// `emalive fake-device --protocol rtc3d` end to end: the binary listens on a free port and says
// where, an Rtc3dSource streams the built-in session from it, SIGTERM ends it with its summary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>

#include "drivers/rtc3d/rtc3d_source.hpp"
#include "tests/drivers/child_process.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/rtc3d/rtc3d_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using ::testing::HasSubstr;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Rtc3dCli, FakeDeviceStreamsTheBuiltinSessionToAClientAndStopsOnSigterm) {
  TempDir dir;
  ChildProcess device(emaliveBinary(),
                      {"fake-device", "--protocol", "rtc3d", "--listen", "127.0.0.1:0", "--source", "replay:builtin?loop=1"},
                      dir / "device.err");
  const std::optional<std::string> line = device.readLine();
  ASSERT_TRUE(line) << slurp(dir / "device.err");
  const std::string prefix = "listening on 127.0.0.1:";
  ASSERT_EQ(line->rfind(prefix, 0), 0u) << *line;
  const auto port = static_cast<std::uint16_t>(std::stoi(line->substr(prefix.size())));
  ASSERT_GT(port, 0);

  drivers::Rtc3dSource src(loopbackOptions(port));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForFrames(40)) << slurp(dir / "device.err");
  src.stop();
  const auto frames = sink.frames();
  // fake-device starts the session with the first StreamFrames: the client gets it from its start.
  EXPECT_EQ(frames[0].device.counter, 0u);
  for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_EQ(frames[k].seq, frames[k - 1].seq + 1);
  EXPECT_EQ(frames[0].kind, protocol::FrameKind::Poses);
  // The built-in session is AG500 amplitudes: the program solves them into the device's poses.
  EXPECT_NE(frames.back().valid_mask, 0u);
  EXPECT_GT(frames[0].sensors, 0);
  const drivers::SourceDevice d = src.device();
  EXPECT_EQ(d.model, "NDI Wave");
  EXPECT_GT(d.nominal_rate_hz, 0);
  EXPECT_EQ(d.labels.size(), static_cast<std::size_t>(frames[0].sensors));
  EXPECT_EQ(src.counters().decode_errors, 0u);

  device.signal(SIGTERM);
  ASSERT_EQ(device.wait(std::chrono::seconds(20)), std::optional<int>(0)) << slurp(dir / "device.err");
  const std::string err = slurp(dir / "device.err");
  EXPECT_THAT(err, HasSubstr("emalive fake-device (rtc3d): played "));
  EXPECT_THAT(err, HasSubstr("connections 1"));
}

}  // namespace
}  // namespace emalive::test
