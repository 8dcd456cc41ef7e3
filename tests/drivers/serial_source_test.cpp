// The serial source over real kernel pseudo-terminals: clean stream, byte corruption, lost bytes,
// the port vanishing and coming back. Every good frame must arrive, in order, and every bad one
// must be counted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "drivers/serial/serial_source.hpp"
#include "protocol/link/link_encoder.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/drivers/pty_pair.hpp"
#include "tests/test_support.hpp"

namespace emalive::drivers {
namespace {

using protocol::link::kFrameSize;
using test::CollectingSink;
using test::makeFrame;
using test::PtyPair;

std::vector<std::uint8_t> encodeRange(std::uint64_t first, std::uint64_t count) {
  std::vector<std::uint8_t> out;
  for (std::uint64_t s = first; s < first + count; ++s) protocol::link::appendFrame(makeFrame(s), out);
  return out;
}

std::size_t portOpenings(const std::vector<SourceStatus>& st) {
  std::size_t n = 0;
  for (const auto& s : st)
    if (s.state == SourceState::Connecting && s.reason == "port open, waiting for frames") ++n;
  return n;
}

bool waitPortOpen(CollectingSink& sink, std::size_t times) {
  return sink.waitFor([times](const auto&, const auto& st) { return portOpenings(st) >= times; });
}

SerialOptions optionsFor(const std::string& device) {
  SerialOptions o;
  o.device = device;
  o.max_backoff_ms = 50;
  return o;
}

void writeChunked(PtyPair& pty, const std::vector<std::uint8_t>& bytes) {
  for (std::size_t at = 0; at < bytes.size(); at += 777)
    pty.write(bytes.data() + at, std::min<std::size_t>(777, bytes.size() - at));
}

void expectSameAmps(const protocol::Frame& got) {
  protocol::Frame want = makeFrame(got.seq);
  EXPECT_EQ(std::memcmp(got.amp.data(), want.amp.data(), 288), 0) << "seq " << got.seq;
  EXPECT_EQ(got.valid_mask, want.valid_mask);
}

TEST(SerialSource, DeliversACleanStreamInOrder) {
  PtyPair pty;
  SerialSource src(optionsFor(pty.slavePath()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  const std::uint64_t n = 2000;
  writeChunked(pty, encodeRange(0, n));
  ASSERT_TRUE(sink.waitForFrames(n));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), n);
  for (std::uint64_t k = 0; k < n; ++k) {
    ASSERT_EQ(got[k].seq, k);
    expectSameAmps(got[k]);
    EXPECT_GT(got[k].t_received_ns, 0);
  }
  SourceCounters c = src.counters();
  EXPECT_EQ(c.frames, n);
  EXPECT_EQ(c.crc_errors, 0u);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.bytes_received, n * kFrameSize);
  EXPECT_EQ(src.status().state, SourceState::Disconnected);  // after stop()
}

// Sends n frames with faults applied to each byte, then one clean frame, and checks that exactly
// the frames the faults did not touch arrived, in order, and that the rest are counted as missing.
void runFaultyStream(bool corrupt, double rate, std::uint64_t seed) {
  PtyPair pty;
  SerialSource src(optionsFor(pty.slavePath()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  const std::uint64_t n = 1500;
  std::vector<std::uint8_t> clean = encodeRange(0, n), sent;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::set<std::uint64_t> damaged;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    if (u(rng) < rate) {
      damaged.insert(i / kFrameSize);
      if (corrupt) sent.push_back(static_cast<std::uint8_t>(clean[i] ^ (1 + rng() % 255)));
      continue;  // dropped
    }
    sent.push_back(clean[i]);
  }
  std::vector<std::uint8_t> tail = encodeRange(n, 1);
  sent.insert(sent.end(), tail.begin(), tail.end());
  writeChunked(pty, sent);
  ASSERT_TRUE(sink.waitFor([n](const auto& f, const auto&) { return !f.empty() && f.back().seq == n; }));
  src.stop();
  auto got = sink.frames();
  std::vector<std::uint64_t> want, seqs;
  for (std::uint64_t s = 0; s <= n; ++s)
    if (!damaged.count(s)) want.push_back(s);
  for (const auto& f : got) {
    seqs.push_back(f.seq);
    expectSameAmps(f);
  }
  EXPECT_EQ(seqs, want);
  ASSERT_GT(damaged.size(), 10u);
  SourceCounters c = src.counters();
  EXPECT_EQ(c.frames, want.size());
  EXPECT_EQ(c.frames + c.missing_frames, n + 1 - want.front());
  EXPECT_GT(c.crc_errors, 0u);
  EXPECT_GT(c.resyncs, 0u);
}

TEST(SerialSource, OnePercentByteCorruptionCostsOnlyTheDamagedFrames) { runFaultyStream(true, 0.01, 11); }

TEST(SerialSource, DroppedBytesCostOnlyTheDamagedFrames) { runFaultyStream(false, 0.001, 12); }

TEST(SerialSource, ReconnectsWhenThePortVanishesAndReappears) {
  test::TempDir dir;
  auto link = dir / "ttyEMA";
  auto first = std::make_unique<PtyPair>();
  first->linkAs(link);
  SerialSource src(optionsFor(link.string()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  writeChunked(*first, encodeRange(0, 100));
  ASSERT_TRUE(sink.waitForFrames(100));
  first.reset();  // the far end goes away: read fails, the slave node disappears
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  PtyPair second;
  second.linkAs(link);
  ASSERT_TRUE(waitPortOpen(sink, 2));
  writeChunked(second, encodeRange(100, 100));
  ASSERT_TRUE(sink.waitForFrames(200));
  src.stop();
  auto got = sink.frames();
  for (std::uint64_t k = 0; k < 200; ++k) ASSERT_EQ(got[k].seq, k);
  EXPECT_EQ(src.counters().reconnects, 1u);
  bool saw_reason = false;
  for (const auto& s : sink.statuses())
    if (s.state == SourceState::Disconnected && s.reason.find(link.string()) != std::string::npos) saw_reason = true;
  EXPECT_TRUE(saw_reason);
}

TEST(SerialSource, AppliesBaudAndHardwareFlowControlFromTheOptions) {
  PtyPair pty;
  SerialOptions o = optionsFor(pty.slavePath());
  o.baud = 115200;
  o.flow = FlowControl::Hardware;
  SerialSource src(o);
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  termios t{};
  ASSERT_EQ(tcgetattr(pty.master(), &t), 0);
  EXPECT_EQ(cfgetospeed(&t), static_cast<speed_t>(B115200));
  EXPECT_NE(t.c_cflag & CRTSCTS, 0u);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB), 0u);
  writeChunked(pty, encodeRange(0, 20));
  ASSERT_TRUE(sink.waitForFrames(20));
  src.stop();
}

TEST(SerialSource, WaitsForAPortThatDoesNotExistYet) {
  test::TempDir dir;
  auto link = dir / "ttyLATE";
  SerialSource src(optionsFor(link.string()));
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  EXPECT_THAT(src.status().reason, ::testing::HasSubstr("open " + link.string()));
  PtyPair pty;
  pty.linkAs(link);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  writeChunked(pty, encodeRange(0, 10));
  ASSERT_TRUE(sink.waitForFrames(10));
  src.stop();
  EXPECT_EQ(src.counters().reconnects, 0u);
}

TEST(SerialSource, ReportsAStallAndRecoversFromIt) {
  PtyPair pty;
  SerialOptions o = optionsFor(pty.slavePath());
  o.stall_ms = 50;
  SerialSource src(o);
  CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(waitPortOpen(sink, 1));
  writeChunked(pty, encodeRange(0, 5));
  ASSERT_TRUE(sink.waitForFrames(5));
  ASSERT_TRUE(sink.waitForState(SourceState::Stalled));  // nothing more is sent
  writeChunked(pty, encodeRange(5, 5));
  ASSERT_TRUE(sink.waitForFrames(10));
  ASSERT_TRUE(sink.waitFor([](const auto&, const auto& st) { return st.back().state == SourceState::Streaming; }));
  src.stop();
}

}  // namespace
}  // namespace emalive::drivers
