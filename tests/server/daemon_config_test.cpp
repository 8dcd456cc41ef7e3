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
  EXPECT_EQ(c.http.bind, "127.0.0.1");
  EXPECT_EQ(c.http.port, 8080);
  EXPECT_EQ(c.pipeline.coordinates, Coordinates::Head);
  EXPECT_EQ(c.solver.polarity, emalive::core::T6Polarity::New);
}

TEST(DaemonConfig, RoundTripsThroughJson) {
  DaemonConfig c;
  c.http.port = 9001;
  c.http.allowed_origins = {"https://ema.example.org"};
  c.pipeline.coordinates = Coordinates::Autokal;
  c.solver.polarity = emalive::core::T6Polarity::Old;
  c.recording.start = true;
  c.limits.max_clients = 12;
  const DaemonConfig back = parseDaemonConfig(toJson(c), "x");
  EXPECT_EQ(toJson(back), toJson(c));
  EXPECT_EQ(back.pipeline.coordinates, Coordinates::Autokal);
  EXPECT_EQ(back.solver.polarity, emalive::core::T6Polarity::Old);
  EXPECT_EQ(back.limits.max_clients, 12u);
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
  // Enums list what they accept.
  EXPECT_NE(errorFor({{"solver", {{"polarity", "inverted"}}}}).find(R"(one of "new", "old")"), std::string::npos);
  // A negative count does not wrap into a huge unsigned one.
  EXPECT_NE(errorFor({{"limits", {{"max_clients", -1}}}}).find("limits.max_clients"), std::string::npos);
  EXPECT_NE(errorFor({{"health", {{"max_solver_failure_rate", 1.5}}}}).find("health.max_solver_failure_rate"), std::string::npos);
}

// Flags change fields after parsing: each part's validate() gives them the checks of the file.
TEST(DaemonConfig, EachPartValidatesValuesSetInCode) {
  const auto errorOf = [](const DaemonConfig& c) {
    try {
      c.validate("command line");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(errorOf(DaemonConfig{}), "");
  DaemonConfig c;
  c.limits.pong_timeout_s = 1;  // below ping_interval_s (5)
  EXPECT_NE(errorOf(c).find("limits.pong_timeout_s"), std::string::npos);
  c = DaemonConfig{};
  c.pipeline.coordinates = Coordinates::Autokal;
  c.pipeline.palate = "palate.json";
  EXPECT_NE(errorOf(c).find("pipeline.palate"), std::string::npos);
  c = DaemonConfig{};
  c.recording.sync_interval_ms = 1;
  EXPECT_NE(errorOf(c).find("recording.sync_interval_ms"), std::string::npos);
  EXPECT_NE(errorOf(c).find("command line"), std::string::npos);
  c = DaemonConfig{};
  c.security.control_token = "short";
  EXPECT_NE(errorOf(c).find("security.control_token"), std::string::npos);
  c = DaemonConfig{};
  c.http.bind = "";
  EXPECT_NE(errorOf(c).find("http.bind"), std::string::npos);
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
