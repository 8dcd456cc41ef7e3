// server/daemon/daemon_config: the JSON configuration and its key-naming errors.
#include <gtest/gtest.h>

#include <fstream>

#include "protocol/format_error.hpp"
#include "server/daemon/daemon_config.hpp"
#include "tests/test_support.hpp"

using emalive::protocol::FormatError;
using namespace emalive::server;
using nlohmann::json;

namespace {

std::string errorFor(const json& j) {
  try {
    parseDaemonConfig(j, "test.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DaemonConfig, ShippedDefaultFileMatchesTheBuiltInDefaults) {
  const auto path = emalive::test::sourceDir() / "config/default.json";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const DaemonConfig c = loadDaemonConfig(path);
  EXPECT_EQ(toJson(c), toJson(DaemonConfig{}));
  EXPECT_EQ(c.bind, "127.0.0.1");
  EXPECT_EQ(c.port, 8080);
}

TEST(DaemonConfig, RoundTripsThroughJson) {
  DaemonConfig c;
  c.port = 9001;
  c.allowed_origins = {"https://ema.example.org"};
  c.coordinates = "autokal";
  c.recording_start = true;
  EXPECT_EQ(toJson(parseDaemonConfig(toJson(c), "x")), toJson(c));
}

TEST(DaemonConfig, ErrorsNameTheKey) {
  EXPECT_NE(errorFor({{"http", {{"port", "eighty"}}}}).find("http.port"), std::string::npos);
  EXPECT_NE(errorFor({{"http", {{"port", 70000}}}}).find("http.port"), std::string::npos);
  EXPECT_NE(errorFor({{"htp", {}}}).find("unknown key 'htp'"), std::string::npos);
  EXPECT_NE(errorFor({{"limits", {{"max_clients", 0}}}}).find("limits.max_clients"), std::string::npos);
  EXPECT_NE(errorFor({{"pipeline", {{"coordinates", "polar"}}}}).find("pipeline.coordinates"), std::string::npos);
  EXPECT_NE(errorFor({{"security", {{"viewer_token", "short"}}}}).find("security.viewer_token"), std::string::npos);
  EXPECT_NE(errorFor({{"recording", {{"start", "yes"}}}}).find("recording.start"), std::string::npos);
  EXPECT_NE(errorFor(json::array()).find("JSON object"), std::string::npos);
}

TEST(DaemonConfig, BadJsonNamesTheLine) {
  emalive::test::TempDir dir;
  const auto file = dir / "bad.json";
  std::ofstream(file) << "{\n  \"source\": \"synth:\",\n  \"http\": {\"port\": 80,,}\n}\n";
  try {
    loadDaemonConfig(file);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    ASSERT_TRUE(e.line());
    EXPECT_EQ(*e.line(), 3u);
  }
  EXPECT_THROW(loadDaemonConfig(dir / "missing.json"), FormatError);
}

TEST(DaemonConfig, RecognisesLoopbackAddresses) {
  EXPECT_TRUE(isLoopbackAddress("127.0.0.1"));
  EXPECT_TRUE(isLoopbackAddress("127.1.2.3"));
  EXPECT_TRUE(isLoopbackAddress("::1"));
  EXPECT_TRUE(isLoopbackAddress("localhost"));
  EXPECT_FALSE(isLoopbackAddress("0.0.0.0"));
  EXPECT_FALSE(isLoopbackAddress("192.168.1.5"));
  EXPECT_FALSE(isLoopbackAddress("::"));
}
