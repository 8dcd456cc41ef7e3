// End to end through the `emalive` binary: fake-device on a PTY -> record over the serial path
// must give back the replayed file byte for byte; SIGINT stops cleanly; kill -9 leaves readable
// files; fault injection never lets a corrupt frame through.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <termios.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "protocol/link/link_decoder.hpp"
#include "tests/drivers/child_process.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::filesystem::path writeSourceFile(const TempDir& dir, std::uint64_t frames) {
  std::vector<protocol::Frame> v;
  for (std::uint64_t s = 0; s < frames; ++s) v.push_back(makeFrame(s * 7 + 3));
  auto path = dir / "source.amp";
  writeAg500Amp(path, v);
  return path;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Waits until the sidecar exists, parses, and says at least `frames` frames are synced.
bool waitForSyncedFrames(const std::filesystem::path& sidecar, std::uint64_t frames) {
  for (int i = 0; i < 3000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!std::filesystem::exists(sidecar)) continue;
    if (readJson(sidecar)["frames"].get<std::uint64_t>() >= frames) return true;
  }
  return false;
}

nlohmann::json recordThroughFakeDevice(const std::filesystem::path& source, std::uint64_t frames, const std::string& query,
                                       const std::vector<std::string>& device_args = {}) {
  TempDir dir;
  std::vector<std::string> args = {"fake-device", "--pty", "--source", "replay:" + source.string() + query};
  args.insert(args.end(), device_args.begin(), device_args.end());
  ChildProcess device(emaliveBinary(), args, dir / "device.err");
  std::optional<std::string> pty = device.readLine();
  EXPECT_TRUE(pty) << slurp(dir / "device.err");
  if (!pty) return {};
  ChildProcess rec(emaliveBinary(),
                   {"record", "--source", "serial:" + *pty, "--out", (dir / "out").string(), "--frames",
                    std::to_string(frames), "--seconds", "120"},
                   dir / "record.err");
  EXPECT_EQ(rec.wait(std::chrono::seconds(150)), std::optional<int>(0)) << slurp(dir / "record.err");
  EXPECT_EQ(device.wait(), std::optional<int>(0)) << slurp(dir / "device.err");
  std::vector<char> want = readBytes(source), got = readBytes(dir / "out" / "0001.amp");
  EXPECT_EQ(got.size(), want.size());
  EXPECT_TRUE(got == want) << "recording differs from the replayed file";
  nlohmann::json j = readJson(dir / "out" / "0001.json");
  EXPECT_EQ(j["frames"], frames);
  EXPECT_EQ(j["complete"], true);
  EXPECT_TRUE(j["gaps"].empty());
  EXPECT_EQ(j["source_counters"]["crc_errors"], 0);
  EXPECT_EQ(j["source"], "serial:" + *pty);
  return j;
}

TEST(RecordCli, RecordingThroughTheFakeDeviceIsByteIdenticalToTheSource) {
  TempDir dir;
  recordThroughFakeDevice(writeSourceFile(dir, 600), 600, "?speed=4");
}

TEST(RecordCli, RecordingTheRealDemoSweepThroughTheFakeDeviceIsByteIdentical) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  recordThroughFakeDevice(sharedDataDir() / "ag500-tapadm-demo/0001.amp", 250, "?speed=2");
}

TEST(RecordCli, DeviceStallsAreReportedAndLoseNothing) {
  TempDir dir;
  nlohmann::json j = recordThroughFakeDevice(writeSourceFile(dir, 200), 200, "?speed=2",
                                             {"--stall-ms", "600", "--stall-every", "0.5"});
  std::vector<std::string> states;
  for (const auto& e : j["status_events"]) states.push_back(e["state"]);
  EXPECT_THAT(states, ::testing::Contains("stalled"));
  EXPECT_EQ(states.back(), "streaming");  // recovered after the last stall
}

TEST(RecordCli, StopsCleanlyOnSigint) {
  TempDir dir;
  auto source = writeSourceFile(dir, 100);
  ChildProcess rec(emaliveBinary(),
                   {"record", "--source", "replay:" + source.string() + "?loop=1&speed=4", "--out",
                    (dir / "out").string(), "--sync-ms", "50"},
                   dir / "record.err");
  ASSERT_TRUE(waitForSyncedFrames(dir / "out" / "0001.json", 150));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(), std::optional<int>(0)) << slurp(dir / "record.err");
  nlohmann::json j = readJson(dir / "out" / "0001.json");
  EXPECT_EQ(j["complete"], true);
  std::uint64_t n = j["frames"];
  std::vector<char> got = readBytes(dir / "out" / "0001.amp"), one = readBytes(source);
  ASSERT_EQ(got.size(), n * 288);
  for (std::uint64_t i = 0; i < n; ++i)
    ASSERT_EQ(std::memcmp(got.data() + 288 * i, one.data() + 288 * (i % 100), 288), 0) << "sample " << i;
  EXPECT_EQ(j["last_seq"], n - 1);
}

TEST(RecordCli, KillDashNineLosesAtMostTheLastIntervalAndLeavesReadableFiles) {
  TempDir dir;
  auto source = writeSourceFile(dir, 100);
  ChildProcess rec(emaliveBinary(),
                   {"record", "--source", "replay:" + source.string() + "?loop=1&speed=4", "--out",
                    (dir / "out").string(), "--sync-ms", "100"},
                   dir / "record.err");
  ASSERT_TRUE(waitForSyncedFrames(dir / "out" / "0001.json", 300));
  rec.signal(SIGKILL);
  ASSERT_EQ(rec.wait(), std::optional<int>(128 + SIGKILL));
  nlohmann::json j = readJson(dir / "out" / "0001.json");  // complete JSON despite the kill
  EXPECT_EQ(j["complete"], false);
  std::uint64_t synced = j["frames"];
  std::vector<char> got = readBytes(dir / "out" / "0001.amp"), one = readBytes(source);
  ASSERT_EQ(got.size() % 288, 0u) << "the .amp must hold whole samples";
  ASSERT_GE(got.size() / 288, synced);
  for (std::uint64_t i = 0; i < got.size() / 288; ++i)
    ASSERT_EQ(std::memcmp(got.data() + 288 * i, one.data() + 288 * (i % 100), 288), 0) << "sample " << i;
}

TEST(RecordCli, ABadSourceUriIsAUsageErrorNamingThePart) {
  TempDir dir;
  ChildProcess rec(emaliveBinary(), {"record", "--source", "replay:x.amp?sped=2", "--out", (dir / "o").string()},
                   dir / "record.err");
  EXPECT_EQ(rec.wait(), std::optional<int>(2));
  EXPECT_THAT(slurp(dir / "record.err"), ::testing::HasSubstr("unknown parameter 'sped'"));
  ChildProcess missing(emaliveBinary(), {"record", "--source", "replay:/nonexistent.amp", "--out", (dir / "o").string()},
                       dir / "missing.err");
  EXPECT_EQ(missing.wait(), std::optional<int>(1));
  EXPECT_THAT(slurp(dir / "missing.err"), ::testing::HasSubstr("/nonexistent.amp"));
}

TEST(RecordCli, RecordsTheSimulatorAsASynthSource) {
  TempDir dir;
  ChildProcess rec(emaliveBinary(),
                   {"record", "--source", "synth:seed=3&noise=0.0004&speed=0", "--out", (dir / "out").string(), "--frames",
                    "120"},
                   dir / "record.err");
  ASSERT_EQ(rec.wait(), std::optional<int>(0)) << slurp(dir / "record.err");
  std::vector<char> got = readBytes(dir / "out" / "0001.amp");
  ASSERT_EQ(got.size(), 120u * 288);
  nlohmann::json j = readJson(dir / "out" / "0001.json");
  EXPECT_EQ(j["frames"], 120);
  EXPECT_EQ(j["last_seq"], 119);
  // Simulated amplitudes: finite, not all equal, within the normalised range of a real sweep.
  const float* v = reinterpret_cast<const float*>(got.data());
  float lo = v[0], hi = v[0];
  for (std::size_t i = 0; i < 120 * 72; ++i) {
    ASSERT_TRUE(std::isfinite(v[i]));
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  EXPECT_LT(lo, hi);
  EXPECT_LT(std::max(-lo, hi), 100.0f);
  // The same seed gives the same session.
  ChildProcess again(emaliveBinary(),
                     {"record", "--source", "synth:seed=3&noise=0.0004&speed=0", "--out", (dir / "out").string(),
                      "--frames", "120"},
                     dir / "again.err");
  ASSERT_EQ(again.wait(), std::optional<int>(0)) << slurp(dir / "again.err");
  EXPECT_TRUE(readBytes(dir / "out" / "0002.amp") == got);
}

TEST(FakeDeviceCli, CorruptedBytesNeverYieldACorruptFrame) {
  TempDir dir;
  const std::uint64_t n = 500;
  auto source = writeSourceFile(dir, n);
  std::vector<char> file = readBytes(source);
  ChildProcess device(emaliveBinary(),
                      {"fake-device", "--pty", "--source", "replay:" + source.string() + "?speed=8", "--corrupt",
                       "0.0005", "--drop", "0.0005", "--seed", "5", "--linger-ms", "300"},
                      dir / "device.err");
  std::optional<std::string> pty = device.readLine();
  ASSERT_TRUE(pty);
  int fd = ::open(pty->c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fd, 0);
  protocol::link::LinkDecoder decoder;
  std::vector<protocol::Frame> frames;
  std::uint8_t buf[4096];
  for (;;) {  // until the device closes its end (EIO) after the last frame
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 30000) <= 0) break;
    ssize_t r = ::read(fd, buf, sizeof buf);
    if (r <= 0) break;
    decoder.feed(buf, static_cast<std::size_t>(r), 0, [&](const protocol::Frame& f) { frames.push_back(f); });
  }
  ::close(fd);
  ASSERT_EQ(device.wait(), std::optional<int>(0)) << slurp(dir / "device.err");
  std::set<std::uint64_t> seen;
  for (const auto& f : frames) {
    ASSERT_LT(f.seq, n);
    ASSERT_TRUE(seen.insert(f.seq).second);
    ASSERT_EQ(std::memcmp(f.amp.data(), file.data() + 288 * f.seq, 288), 0) << "seq " << f.seq;
  }
  EXPECT_GT(frames.size(), n / 2);
  EXPECT_LT(frames.size(), n);  // ~27 % of frames take a hit at these rates
  EXPECT_GT(decoder.counters().crc_errors + decoder.counters().bad_headers, 0u);
  EXPECT_THAT(slurp(dir / "device.err"), ::testing::HasSubstr("sent 500 frames"));
}

}  // namespace
}  // namespace emalive::test
