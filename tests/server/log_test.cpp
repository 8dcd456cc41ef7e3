// The one logger (server/log/log.hpp): levels, parsing, and rate-limited call sites.
#include "server/log/log.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace emalive;

namespace {

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(Log, LevelsParseByNameAndFilter) {
  EXPECT_EQ(logging::parseLevel("debug"), logging::Level::Debug);
  EXPECT_EQ(logging::parseLevel("off"), logging::Level::Off);
  EXPECT_FALSE(logging::parseLevel("verbose"));
  EXPECT_FALSE(logging::parseLevel("INFO"));
  logging::setLevel(logging::Level::Warn);
  testing::internal::CaptureStderr();
  logging::logf(logging::Level::Info, "not shown %d", 1);
  logging::logf(logging::Level::Warn, "shown %d", 2);
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("not shown"), std::string::npos) << out;
  EXPECT_NE(out.find("[warning] shown 2"), std::string::npos) << out;
  EXPECT_FALSE(logging::enabled(logging::Level::Debug));
  logging::setLevel(logging::Level::Info);
}

// The probe's flood: a failing frame logged at the frame rate. One line per window, and the next
// line logged says how many were left out.
TEST(Log, ARateLimitedSiteLogsOncePerWindowAndCountsTheRest) {
  logging::setLevel(logging::Level::Info);
  logging::RateLimited limit(0.2);
  testing::internal::CaptureStderr();
  for (int i = 0; i < 812; ++i) limit.logf(logging::Level::Error, "processing error on frame %d", i);
  EXPECT_EQ(limit.suppressed(), 811u);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  limit.logf(logging::Level::Error, "processing error on frame %d", 9000);
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(countOf(out, "processing error on frame"), 2) << out;
  EXPECT_NE(out.find("processing error on frame 0\n"), std::string::npos) << out;
  EXPECT_NE(out.find("processing error on frame 9000 (repeated 811 times in 0 s)"), std::string::npos) << out;
  EXPECT_EQ(limit.suppressed(), 0u);
}

TEST(Log, ADisabledLevelIsNotEvenCounted) {
  logging::setLevel(logging::Level::Error);
  logging::RateLimited limit(10);
  testing::internal::CaptureStderr();
  for (int i = 0; i < 5; ++i) limit.logf(logging::Level::Info, "quiet %d", i);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(limit.suppressed(), 0u);
  logging::setLevel(logging::Level::Info);
}
