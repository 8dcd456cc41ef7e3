// The recorder: raw .amp sweeps, sidecar, sync cadence, numbering, overflow accounting.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "server/pipeline/recorder.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

RecorderOptions optionsIn(const std::filesystem::path& dir) {
  RecorderOptions o;
  o.dir = dir;
  o.source = "replay:test.amp";
  return o;
}

TEST(Recorder, WritesRawSamplesAndASidecarWithTheGaps) {
  test::TempDir dir;
  Recorder rec(optionsIn(dir / "session"));  // folder created
  rec.setCountersProvider([] {
    drivers::SourceCounters c;
    c.crc_errors = 3;
    return c;
  });
  rec.start();
  EXPECT_EQ(rec.dataPath(), dir / "session" / "0001.amp");
  std::vector<protocol::Frame> sent;
  for (std::uint64_t s = 0; s < 300; ++s) {
    if (s >= 100 && s < 105) continue;  // lost on the way
    sent.push_back(test::makeFrame(s));
    rec.onFrame(sent.back());
  }
  rec.onStatus({drivers::SourceState::Stalled, "no frame for 200 ms"});
  rec.stop();
  EXPECT_TRUE(rec.error().empty()) << rec.error();
  std::vector<char> bytes = test::readBytes(rec.dataPath());
  ASSERT_EQ(bytes.size(), sent.size() * 288);
  for (std::size_t i = 0; i < sent.size(); ++i)
    ASSERT_EQ(std::memcmp(bytes.data() + 288 * i, sent[i].amp.data(), 288), 0) << "sample " << i;
  nlohmann::json j = readJson(rec.sidecarPath());
  EXPECT_EQ(j["amp_file"], "0001.amp");
  EXPECT_EQ(j["source"], "replay:test.amp");
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["frames"], sent.size());
  EXPECT_EQ(j["first_seq"], 0);
  EXPECT_EQ(j["last_seq"], 299);
  EXPECT_EQ(j["layout"]["values_per_sample"], 72);
  EXPECT_DOUBLE_EQ(j["rate_hz"].get<double>(), 200.0);
  ASSERT_EQ(j["gaps"].size(), 1u);
  EXPECT_EQ(j["gaps"][0]["sample"], 100);
  EXPECT_EQ(j["gaps"][0]["after_seq"], 99);
  EXPECT_EQ(j["gaps"][0]["next_seq"], 105);
  EXPECT_EQ(j["gaps"][0]["missing"], 5);
  EXPECT_EQ(j["source_counters"]["crc_errors"], 3);
  ASSERT_EQ(j["status_events"].size(), 1u);
  EXPECT_EQ(j["status_events"][0]["state"], "stalled");
  EXPECT_FALSE(j["start_time_utc"].get<std::string>().empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "session" / "0001.json.tmp"));
}

TEST(Recorder, NumbersANewSweepAfterTheExistingOnes) {
  test::TempDir dir;
  std::ofstream(dir / "0001.amp").put('x');
  std::ofstream(dir / "0007.amp").put('x');
  std::ofstream(dir / "0009.txt").put('x');  // not a sweep
  EXPECT_EQ(Recorder::nextSweepNumber(dir.path()), 8);
  std::ofstream(dir / "0007.pos").put('x');  // a sweep's positions share its number
  EXPECT_EQ(Recorder::nextSweepNumber(dir.path()), 8);
  Recorder rec(optionsIn(dir.path()));
  rec.start();
  rec.stop();
  EXPECT_EQ(rec.dataPath().filename(), "0008.amp");
  EXPECT_EQ(std::filesystem::file_size(rec.dataPath()), 0u);
  EXPECT_EQ(readJson(rec.sidecarPath())["frames"], 0);
}

TEST(Recorder, PutsDataOnDiskOnTheSyncCadenceWhileRunning) {
  test::TempDir dir;
  RecorderOptions o = optionsIn(dir.path());
  o.sync_interval = std::chrono::milliseconds(20);
  Recorder rec(o);
  rec.start();
  for (std::uint64_t s = 0; s < 10; ++s) rec.onFrame(test::makeFrame(s));
  // Not stopped: the sidecar and the .amp on disk must catch up by themselves.
  bool synced = false;
  for (int i = 0; i < 3000 && !synced; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      synced = readJson(rec.sidecarPath())["frames"] == 10;
    } catch (const nlohmann::json::exception&) {
      FAIL() << "sidecar on disk is not valid JSON";
    }
  }
  ASSERT_TRUE(synced);
  EXPECT_EQ(std::filesystem::file_size(rec.dataPath()), 10u * 288);
  EXPECT_EQ(readJson(rec.sidecarPath())["complete"], false);
  EXPECT_EQ(rec.stats().frames_synced, 10u);
  rec.stop();
  EXPECT_EQ(readJson(rec.sidecarPath())["complete"], true);
}

TEST(Recorder, EveryFrameIsEitherWrittenOrCountedAsDropped) {
  test::TempDir dir;
  RecorderOptions o = optionsIn(dir.path());
  o.queue_frames = 8;
  Recorder rec(o);
  rec.start();
  const std::uint64_t n = 50000;
  for (std::uint64_t s = 0; s < n; ++s) rec.onFrame(test::makeFrame(s));
  rec.stop();
  RecorderStats st = rec.stats();
  EXPECT_EQ(st.frames_written + st.frames_dropped, n);
  EXPECT_EQ(std::filesystem::file_size(rec.dataPath()), st.frames_written * 288);
  nlohmann::json j = readJson(rec.sidecarPath());
  std::uint64_t missing = 0;
  for (const auto& g : j["gaps"]) missing += g["missing"].get<std::uint64_t>();
  // Drops inside the stream are gaps; drops after the last written frame are not visible as one.
  EXPECT_EQ(missing + (n - 1 - j["last_seq"].get<std::uint64_t>()) + j["first_seq"].get<std::uint64_t>(),
            st.frames_dropped);
  EXPECT_EQ(j["recorder"]["dropped_frames"], st.frames_dropped);
}

TEST(Recorder, FailsToStartInAFolderItCannotCreate) {
  test::TempDir dir;
  std::ofstream(dir / "file").put('x');
  Recorder rec(optionsIn(dir / "file" / "sub"));
  EXPECT_THROW(rec.start(), std::runtime_error);
}

}  // namespace
}  // namespace emalive::server
