// The device-link codec: framing, CRC, resynchronisation after corruption and loss.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "protocol/link/link_decoder.hpp"
#include "protocol/link/link_encoder.hpp"
#include "tests/drivers/driver_test_support.hpp"

namespace emalive::protocol::link {
namespace {

using test::makeFrame;

std::vector<std::uint8_t> encodeRange(std::uint64_t first, std::uint64_t count) {
  std::vector<std::uint8_t> out;
  for (std::uint64_t s = first; s < first + count; ++s) appendFrame(makeFrame(s), out);
  return out;
}

struct Collected {
  std::vector<Frame> frames;
  LinkDecoder::FrameCallback cb() {
    return [this](const Frame& f) { frames.push_back(f); };
  }
};

void expectSameFrame(const Frame& got, const Frame& want) {
  EXPECT_EQ(got.seq, want.seq);
  EXPECT_DOUBLE_EQ(got.t_device_s, want.t_device_s);
  EXPECT_EQ(got.valid_mask, want.valid_mask);
  EXPECT_EQ(std::memcmp(got.amp.data(), want.amp.data(), 4 * protocol::kAg500ValuesPerFrame), 0) << "seq " << want.seq;
}

TEST(LinkCrc, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(LinkEncoder, LaysOutTheDocumentedBytes) {
  Frame f = makeFrame(0x01020304);
  f.t_device_s = 1.5;
  f.valid_mask = 0x0ABC;
  f.amp[0] = 1.0f;  // 0x3F800000
  EncodedFrame b = encodeFrame(f);
  ASSERT_EQ(b.size(), 316u);
  EXPECT_EQ(b[0], 0xA5); EXPECT_EQ(b[1], 0x5A); EXPECT_EQ(b[2], 0xC3); EXPECT_EQ(b[3], 0x3C);
  EXPECT_EQ(b[4], 1); EXPECT_EQ(b[5], 1);
  EXPECT_EQ(b[6] | (b[7] << 8), 304);
  EXPECT_EQ(b[8], 0x04); EXPECT_EQ(b[11], 0x01);
  std::uint64_t us = 0;
  for (int i = 0; i < 8; ++i) us |= static_cast<std::uint64_t>(b[12 + i]) << (8 * i);
  EXPECT_EQ(us, 1500000u);
  EXPECT_EQ(b[20] | (b[21] << 8), 0x0ABC);
  EXPECT_EQ(b[22], 12); EXPECT_EQ(b[23], 6);
  EXPECT_EQ(b[24], 0x00); EXPECT_EQ(b[27], 0x3F);
  std::uint32_t crc = b[312] | (b[313] << 8) | (b[314] << 16) | (static_cast<std::uint32_t>(b[315]) << 24);
  EXPECT_EQ(crc, crc32(&b[4], 308));
}

TEST(LinkDecoder, RoundTripsFramesBitExactly) {
  std::vector<std::uint8_t> bytes = encodeRange(0, 20);
  LinkDecoder d;
  Collected c;
  d.feed(bytes.data(), bytes.size(), 77, c.cb());
  ASSERT_EQ(c.frames.size(), 20u);
  for (std::uint64_t s = 0; s < 20; ++s) {
    expectSameFrame(c.frames[s], makeFrame(s));
    EXPECT_EQ(c.frames[s].t_received_ns, 77);
  }
  EXPECT_EQ(d.counters().frames, 20u);
  EXPECT_EQ(d.counters().bytes_discarded, 0u);
  EXPECT_EQ(d.counters().resyncs, 0u);
  EXPECT_EQ(d.bufferedBytes(), 0u);
}

TEST(LinkDecoder, HandlesEverySplitOfTheStream) {
  std::vector<std::uint8_t> bytes = encodeRange(5, 4);
  // One byte at a time.
  {
    LinkDecoder d;
    Collected c;
    for (std::uint8_t b : bytes) d.feed(&b, 1, 0, c.cb());
    ASSERT_EQ(c.frames.size(), 4u);
    for (int i = 0; i < 4; ++i) expectSameFrame(c.frames[i], makeFrame(5 + i));
  }
  // Two reads split at every possible position.
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    LinkDecoder d;
    Collected c;
    d.feed(bytes.data(), cut, 0, c.cb());
    d.feed(bytes.data() + cut, bytes.size() - cut, 0, c.cb());
    ASSERT_EQ(c.frames.size(), 4u) << "cut at " << cut;
    EXPECT_EQ(d.counters().bytes_discarded, 0u);
  }
  // Random chunk sizes, several frames per read.
  std::vector<std::uint8_t> many = encodeRange(0, 300);
  std::mt19937 rng(3);
  LinkDecoder d;
  Collected c;
  for (std::size_t at = 0; at < many.size();) {
    std::size_t n = std::min<std::size_t>(many.size() - at, rng() % 2000);
    d.feed(many.data() + at, n, 0, c.cb());
    at += n;
  }
  ASSERT_EQ(c.frames.size(), 300u);
  for (std::uint64_t s = 0; s < 300; ++s) EXPECT_EQ(c.frames[s].seq, s);
}

TEST(LinkDecoder, DropsAFrameWithAnyByteChangedAndKeepsItsNeighbours) {
  std::vector<std::uint8_t> clean = encodeRange(10, 3);
  for (std::size_t pos = kFrameSize; pos < 2 * kFrameSize; ++pos) {
    std::vector<std::uint8_t> bytes = clean;
    bytes[pos] ^= 0x40;
    LinkDecoder d;
    Collected c;
    d.feed(bytes.data(), bytes.size(), 0, c.cb());
    ASSERT_EQ(c.frames.size(), 2u) << "byte " << pos - kFrameSize << " of the middle frame changed";
    expectSameFrame(c.frames[0], makeFrame(10));
    expectSameFrame(c.frames[1], makeFrame(12));
    const LinkCounters& k = d.counters();
    EXPECT_EQ(k.gaps, 1u);
    EXPECT_EQ(k.missing_frames, 1u);
    EXPECT_EQ(k.bytes_discarded, kFrameSize);
    EXPECT_EQ(k.resyncs, 1u);
    // A damaged sync word hides the frame; anything else is seen and rejected.
    if (pos - kFrameSize >= 4) {
      EXPECT_EQ(k.crc_errors + k.bad_headers, 1u);
    }
  }
}

TEST(LinkDecoder, ResyncsAfterGarbageThatContainsSyncWords) {
  std::vector<std::uint8_t> bytes;
  std::mt19937 rng(9);
  for (int i = 0; i < 1000; ++i) bytes.push_back(static_cast<std::uint8_t>(rng()));
  for (int k = 0; k < 20; ++k) bytes.insert(bytes.begin() + 37 * k, kSync, kSync + 4);
  std::size_t garbage = bytes.size();
  std::vector<std::uint8_t> frames = encodeRange(0, 5);
  bytes.insert(bytes.end(), frames.begin(), frames.end());
  LinkDecoder d;
  Collected c;
  d.feed(bytes.data(), bytes.size(), 0, c.cb());
  ASSERT_EQ(c.frames.size(), 5u);
  EXPECT_EQ(d.counters().bytes_discarded, garbage);
  EXPECT_EQ(d.counters().resyncs, 1u);
}

TEST(LinkDecoder, LostBytesCostOnlyTheFrameThatLostThem) {
  std::vector<std::uint8_t> bytes = encodeRange(0, 6);
  // Cut 50 bytes out of frame 2 (its sync survives: the decoder must not trust its length).
  bytes.erase(bytes.begin() + 2 * kFrameSize + 100, bytes.begin() + 2 * kFrameSize + 150);
  LinkDecoder d;
  Collected c;
  d.feed(bytes.data(), bytes.size(), 0, c.cb());
  std::vector<std::uint64_t> seqs;
  for (const auto& f : c.frames) seqs.push_back(f.seq);
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{0, 1, 3, 4, 5}));
  EXPECT_EQ(d.counters().crc_errors, 1u);
  EXPECT_EQ(d.counters().missing_frames, 1u);
}

TEST(LinkDecoder, NeverEmitsACorruptFrameUnderRandomCorruption) {
  const std::uint64_t n = 3000;
  std::vector<std::uint8_t> bytes = encodeRange(0, n);
  std::mt19937_64 rng(1234);
  std::set<std::uint64_t> damaged;
  for (std::size_t i = 0; i < bytes.size(); ++i)
    if (rng() % 1000 < 3) {  // 0.3 % of bytes replaced by a different value
      bytes[i] = static_cast<std::uint8_t>(bytes[i] ^ (1 + rng() % 255));
      damaged.insert(i / kFrameSize);
    }
  std::vector<std::uint8_t> tail = encodeRange(n, 1);  // a clean last frame closes the count
  bytes.insert(bytes.end(), tail.begin(), tail.end());
  LinkDecoder d;
  Collected c;
  for (std::size_t at = 0; at < bytes.size(); at += 1000)
    d.feed(bytes.data() + at, std::min<std::size_t>(1000, bytes.size() - at), 0, c.cb());
  std::set<std::uint64_t> got;
  for (const auto& f : c.frames) {
    ASSERT_TRUE(got.insert(f.seq).second) << "duplicate " << f.seq;
    expectSameFrame(f, makeFrame(f.seq));
  }
  for (std::uint64_t s = 0; s <= n; ++s) EXPECT_EQ(got.count(s), damaged.count(s) ? 0u : 1u) << "seq " << s;
  ASSERT_GT(damaged.size(), 100u);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(d.counters().frames + d.counters().missing_frames, n + 1 - *got.begin());
}

TEST(LinkDecoder, ExtendsTheSequenceNumberAcrossTheWrap) {
  LinkDecoder d;
  Collected c;
  std::vector<std::uint8_t> bytes;
  for (std::uint64_t s : {0xFFFFFFFEull, 0xFFFFFFFFull, 0x100000000ull, 0x100000003ull})
    appendFrame(makeFrame(s), bytes);
  d.feed(bytes.data(), bytes.size(), 0, c.cb());
  ASSERT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(c.frames[2].seq, 0x100000000ull);
  EXPECT_EQ(c.frames[3].seq, 0x100000003ull);
  EXPECT_EQ(d.counters().gaps, 1u);
  EXPECT_EQ(d.counters().missing_frames, 2u);
  EXPECT_EQ(d.counters().seq_resets, 0u);
}

TEST(LinkDecoder, CountsASequenceRestartAsAReset) {
  LinkDecoder d;
  Collected c;
  std::vector<std::uint8_t> bytes = encodeRange(100, 3);
  std::vector<std::uint8_t> again = encodeRange(0, 2);
  bytes.insert(bytes.end(), again.begin(), again.end());
  d.feed(bytes.data(), bytes.size(), 0, c.cb());
  ASSERT_EQ(c.frames.size(), 5u);
  EXPECT_EQ(c.frames[3].seq, 0u);
  EXPECT_EQ(d.counters().seq_resets, 1u);
  EXPECT_EQ(d.counters().gaps, 0u);
}

TEST(LinkDecoder, RejectsOtherVersionsAndShapes) {
  EncodedFrame good = encodeFrame(makeFrame(1));
  EncodedFrame v2 = good;
  v2[4] = 2;  // also re-CRC so only the version is wrong
  std::uint32_t crc = crc32(&v2[4], 308);
  for (int i = 0; i < 4; ++i) v2[312 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  EncodedFrame shape = good;
  shape[22] = 16;
  crc = crc32(&shape[4], 308);
  for (int i = 0; i < 4; ++i) shape[312 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  std::vector<std::uint8_t> bytes(v2.begin(), v2.end());
  bytes.insert(bytes.end(), shape.begin(), shape.end());
  EncodedFrame next = encodeFrame(makeFrame(2));
  bytes.insert(bytes.end(), next.begin(), next.end());
  LinkDecoder d;
  Collected c;
  d.feed(bytes.data(), bytes.size(), 0, c.cb());
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].seq, 2u);
  EXPECT_EQ(d.counters().bad_headers, 2u);
}

TEST(LinkDecoder, DiscardBufferedDropsAPartialFrameButKeepsSequenceHistory) {
  std::vector<std::uint8_t> bytes = encodeRange(0, 2);
  LinkDecoder d;
  Collected c;
  d.feed(bytes.data(), kFrameSize + 100, 0, c.cb());
  EXPECT_EQ(d.bufferedBytes(), 100u);
  d.discardBuffered();
  EXPECT_EQ(d.bufferedBytes(), 0u);
  std::vector<std::uint8_t> later = encodeRange(5, 1);
  d.feed(later.data(), later.size(), 0, c.cb());
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(d.counters().missing_frames, 4u);
}

}  // namespace
}  // namespace emalive::protocol::link
