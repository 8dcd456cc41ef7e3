// Replay: exact values, pacing without drift (on a fake clock), speed, pause, seek, loop, AG50x.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "drivers/replay/replay_source.hpp"
#include "protocol/format_error.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::drivers {
namespace {

using test::CollectingSink;
using test::FakeClock;
using test::makeFrame;

std::vector<protocol::Frame> frames(std::uint64_t n) {
  std::vector<protocol::Frame> v;
  for (std::uint64_t s = 0; s < n; ++s) v.push_back(makeFrame(s));
  return v;
}

ReplayOptions opts(const std::filesystem::path& p, double speed = 0.0) {
  ReplayOptions o;
  o.path = p.string();
  o.speed = speed;
  return o;
}

TEST(ReplaySource, EmitsTheFileValuesExactlyThenFinishes) {
  test::TempDir dir;
  auto want = frames(50);
  test::writeAg500Amp(dir / "0001.amp", want);
  ReplaySource src(opts(dir / "0001.amp"));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 50u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seq, i);
    EXPECT_DOUBLE_EQ(got[i].t_device_s, i / 200.0);
    EXPECT_EQ(std::memcmp(got[i].amp.data(), want[i].amp.data(), 288), 0);
  }
  EXPECT_TRUE(src.finished());
  EXPECT_EQ(src.counters().frames, 50u);
}

TEST(ReplaySource, PacesFrameKAtT0PlusKOverRateWithoutDriftOverAnHour) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(200));
  ReplayOptions o = opts(dir / "a.amp", 1.0);
  o.loop = true;
  const std::int64_t t0 = 5'000'000'000;
  const std::int64_t max_late = 3'000'000;  // every wake-up up to 3 ms late
  auto clock = std::make_shared<FakeClock>(t0, max_late);
  ReplaySource src(o, clock);
  const std::uint64_t hour = 200 * 3600;
  std::vector<std::int64_t> emitted;
  emitted.reserve(hour + 1000);
  CollectingSink sink;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  struct TimingSink : FrameSink {
    std::function<void(const protocol::Frame&)> f;
    void onFrame(const protocol::Frame& x) override { f(x); }
    void onStatus(const SourceStatus&) override {}
  } ts;
  ts.f = [&](const protocol::Frame& x) {
    std::lock_guard<std::mutex> lock(m);
    if (emitted.size() <= hour) emitted.push_back(x.t_received_ns);
    if (emitted.size() == hour + 1) {
      done = true;
      cv.notify_all();
    }
  };
  src.start(ts);
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(120), [&] { return done; }));
  }
  src.stop();
  std::int64_t worst = 0;
  for (std::uint64_t k = 0; k <= hour; ++k) {
    std::int64_t due = t0 + static_cast<std::int64_t>(k) * 5'000'000;
    std::int64_t late = emitted[k] - due;
    ASSERT_GE(late, 0) << "frame " << k << " early";
    worst = std::max(worst, late);
  }
  EXPECT_LT(worst, max_late) << "lateness must not accumulate";
  EXPECT_LT(emitted[hour] - (t0 + 3600LL * 1'000'000'000), max_late);
}

TEST(ReplaySource, SpeedFactorScalesTheSchedule) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(20));
  auto clock = std::make_shared<FakeClock>(0);
  ReplayOptions o = opts(dir / "a.amp", 4.0);
  o.rate_hz = 100.0;
  ReplaySource src(o, clock);
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 20u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].t_received_ns, static_cast<std::int64_t>(k) * 2'500'000);  // 10 ms / 4
    EXPECT_DOUBLE_EQ(got[k].t_device_s, k / 100.0);
  }
}

TEST(ReplaySource, StartParameterAndSeekMoveThePosition) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(400));
  ReplayOptions o = opts(dir / "a.amp", 0.0);
  o.start_s = 1.0;  // sample 200 at 200 Hz
  ReplaySource src(o, std::make_shared<FakeClock>(0));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 200u);
  EXPECT_EQ(got.front().seq, 200u);
  EXPECT_EQ(std::memcmp(got.front().amp.data(), makeFrame(200).amp.data(), 288), 0);
}

TEST(ReplaySource, PauseHoldsFramesAndSeekResumesElsewhere) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(1000));
  ReplayOptions o = opts(dir / "a.amp", 1.0);
  ReplaySource src(o);  // real steady clock: 5 ms per frame
  CollectingSink sink;
  src.pause(true);  // before start: the first command the thread sees
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Stalled));
  EXPECT_EQ(src.status().reason, "paused");
  EXPECT_TRUE(sink.frames().empty());
  src.playback()->seek(4.0);  // sample 800
  src.playback()->setSpeed(0.0);
  src.pause(false);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 200u);
  EXPECT_EQ(got.front().seq, 800u);
  EXPECT_EQ(got.back().seq, 999u);
}

TEST(ReplaySource, LoopContinuesTheSequence) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(10));
  ReplayOptions o = opts(dir / "a.amp", 0.0);
  o.loop = true;
  ReplaySource src(o);
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForFrames(35));
  src.stop();
  auto got = sink.frames();
  for (std::size_t k = 0; k < 35; ++k) {
    EXPECT_EQ(got[k].seq, k);
    EXPECT_EQ(std::memcmp(got[k].amp.data(), makeFrame(k % 10).amp.data(), 288), 0);
  }
  EXPECT_FALSE(src.finished());
}

TEST(ReplaySource, MarksChannelsWithNonFiniteValuesInvalid) {
  test::TempDir dir;
  auto v = frames(2);
  v[1].amp[6 * 3 + 2] = std::nanf("");
  test::writeAg500Amp(dir / "a.amp", v);
  ReplaySource src(opts(dir / "a.amp"));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].valid_mask, 0x0FFF);
  EXPECT_EQ(got[1].valid_mask, 0x0FFF & ~(1u << 3));
  EXPECT_TRUE(std::isnan(got[1].amp[6 * 3 + 2]));
}

TEST(ReplaySource, RejectsATruncatedFileNamingTheOffset) {
  test::TempDir dir;
  test::writeAg500Amp(dir / "a.amp", frames(3));
  std::filesystem::resize_file(dir / "a.amp", 3 * 288 - 10);
  try {
    ReplaySource src(opts(dir / "a.amp"));
    FAIL() << "no error";
  } catch (const protocol::FormatError& e) {
    EXPECT_EQ(e.offset(), std::optional<std::uint64_t>(2 * 288));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("278 trailing bytes"));
  }
}

// An AG50x .amp (V003 header, 16 channels, 9 transmitters, 250 Hz) written here.
void writeAg50xAmp(const std::filesystem::path& p, int channels, int samples) {
  std::string keys = "NumberOfChannels=" + std::to_string(channels) + "\nSamplingFrequencyHz=250\n";
  for (int c = 1; c <= channels; ++c) keys += "Calf_Channel_" + std::to_string(c) + "=[ 1 1 1 1 1 1 1 1 1 ]\n";
  std::string head = "AG50xDATA_V003\n00000000\n" + keys;
  std::size_t size = head.size() + 16;
  char num[16];
  std::snprintf(num, sizeof num, "%08zu", size);
  head.replace(15, 8, num);
  head.resize(size, '\0');
  std::ofstream out(p, std::ios::binary);
  out.write(head.data(), static_cast<std::streamsize>(head.size()));
  for (int s = 0; s < samples; ++s)
    for (int c = 0; c < channels; ++c)
      for (int t = 0; t < 9; ++t) {
        float v = static_cast<float>(s * 1000 + c * 10 + t);
        out.write(reinterpret_cast<const char*>(&v), 4);
      }
}

TEST(ReplaySource, DeliversAg50xAmplitudesWithTheFilesChannelsAndTransmitters) {
  test::TempDir dir;
  writeAg50xAmp(dir / "b.amp", 16, 5);
  ReplaySource src(opts(dir / "b.amp"));
  EXPECT_DOUBLE_EQ(src.rateHz(), 250.0);
  EXPECT_EQ(src.header().format, protocol::SweepFormat::Ag50xAmp);
  EXPECT_EQ(src.frameKind(), protocol::FrameKind::Amplitudes);
  EXPECT_EQ(src.device().layout, "16 sensors x 9 transmitters (ag50x-amp)");
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[4].sensors, 16);
  EXPECT_EQ(got[4].transmitters, 9);
  EXPECT_FALSE(got[4].isAg500Amplitudes());  // never fed to the AG500 solver
  EXPECT_EQ(got[4].at(11, 5), 4000.0f + 115.0f);
  EXPECT_EQ(got[4].at(15, 8), 4000.0f + 158.0f);
  EXPECT_EQ(got[2].at(0, 0), 2000.0f);
  EXPECT_EQ(got[2].valid_mask, 0xFFFFu);

  writeAg50xAmp(dir / "c.amp", 8, 2);
  ReplaySource few(opts(dir / "c.amp"));
  CollectingSink s2;
  few.start(s2);
  ASSERT_TRUE(s2.waitForState(SourceState::Disconnected));
  few.stop();
  ASSERT_EQ(s2.frames().size(), 2u);
  EXPECT_EQ(s2.frames()[1].sensors, 8);
  EXPECT_EQ(s2.frames()[1].valid_mask, 0x00FFu);
}

TEST(ReplaySource, ReplaysTheRealDemoSweepByteForByte) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  auto path = test::sharedDataDir() / "ag500-tapadm-demo/0001.amp";
  ReplaySource src(opts(path));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  std::vector<char> bytes = test::readBytes(path);
  ASSERT_EQ(got.size() * 288, bytes.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    ASSERT_EQ(std::memcmp(got[i].amp.data(), bytes.data() + 288 * i, 288), 0) << "sample " << i;
}

}  // namespace
}  // namespace emalive::drivers
