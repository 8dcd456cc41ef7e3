// `emalive fake-device --protocol cs5` end to end: the binary listens on a free port and says
// where, a Cs5Source streams the built-in session from it, SIGTERM ends it with its summary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>

#include "drivers/cs5/cs5_source.hpp"
#include "tests/drivers/child_process.hpp"
#include "tests/drivers/cs5/cs5_test_support.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Cs5Cli, FakeDeviceListensStreamsTheBuiltinSessionAndSummarisesOnSigterm) {
  TempDir dir;
  ChildProcess device(emaliveBinary(),
                      {"fake-device", "--protocol", "cs5", "--listen", "127.0.0.1:0", "--source", "replay:builtin?loop=1"},
                      dir / "device.err");
  const std::optional<std::string> line = device.readLine();
  ASSERT_TRUE(line) << slurp(dir / "device.err");
  ASSERT_THAT(*line, ::testing::StartsWith("listening on 127.0.0.1:"));
  const int port = std::stoi(line->substr(std::string("listening on 127.0.0.1:").size()));
  ASSERT_GT(port, 0);

  drivers::Cs5Source client(cs5ClientOptions(static_cast<std::uint16_t>(port)));
  CollectingSink sink;
  client.start(sink);
  ASSERT_TRUE(sink.waitForFrames(40)) << client.status().reason << "\n" << slurp(dir / "device.err");
  client.stop();
  const std::vector<protocol::Frame> got = sink.frames();
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_GT(got[i].seq, got[i - 1].seq);
  EXPECT_TRUE(got.front().isAg500Amplitudes()) << "the built-in session is an AG500 amplitude session";
  const drivers::SourceDevice d = client.device();
  EXPECT_EQ(d.model, "AG500");
  EXPECT_EQ(client.counters().decode_errors, 0u);

  device.signal(SIGTERM);
  ASSERT_EQ(device.wait(std::chrono::seconds(20)), std::optional<int>(0)) << slurp(dir / "device.err");
  const std::string err = slurp(dir / "device.err");
  EXPECT_THAT(err, ::testing::HasSubstr("emalive fake-device (cs5): played "));
  EXPECT_THAT(err, ::testing::HasSubstr("connections 1"));
}

}  // namespace
}  // namespace emalive::test
