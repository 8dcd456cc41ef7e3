// The cs5 codec without sockets: the four layouts by size, byte-exact round trips, replies
// hand-built at the offsets of the spec table (written independently of the encoder, so they
// check faithfulness to the spec and not only to our own client), the frame conversion rules.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "protocol/device/cs5_snapshot.hpp"
#include "protocol/format_error.hpp"

namespace emalive::protocol {
namespace {

using ::testing::HasSubstr;

constexpr std::size_t kSizes[] = {960, 1248, 1648, 3120};

void putU32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
  b[at + 2] = static_cast<std::uint8_t>(v >> 16);
  b[at + 3] = static_cast<std::uint8_t>(v >> 24);
}

void putF32(std::vector<std::uint8_t>& b, std::size_t at, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  putU32(b, at, bits);
}

std::vector<std::uint8_t> randomBytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  // Some NaN patterns (quiet and signalling, with payloads) and infinities among the floats.
  for (std::size_t at = 8; at + 4 <= n; at += 52) putU32(b, at, (at / 52) % 2 ? 0x7FA00001u : 0xFFC12345u);
  for (std::size_t at = 12; at + 4 <= n; at += 92) putU32(b, at, 0x7F800000u);
  return b;
}

TEST(Cs5Layout, IdentifiesEachOfTheFourSizes) {
  const struct {
    std::size_t size;
    Cs5Layout layout;
    int n, t;
    bool head;
    const char* model;
    double rate;
  } want[] = {{960, Cs5Layout::Ag500, 12, 6, false, "AG500", 200},
              {1248, Cs5Layout::Ag501x12, 12, 9, false, "AG501", 250},
              {1648, Cs5Layout::Ag501x16, 16, 9, false, "AG501", 250},
              {3120, Cs5Layout::Ag501x24, 24, 9, true, "AG501", 250}};
  for (const auto& w : want) {
    ASSERT_EQ(cs5LayoutForSize(w.size), w.layout) << w.size;
    EXPECT_EQ(cs5LayoutFromSize(w.size), w.layout);
    const Cs5LayoutInfo& l = cs5LayoutInfo(w.layout);
    EXPECT_EQ(l.sensors, w.n);
    EXPECT_EQ(l.transmitters, w.t);
    EXPECT_EQ(l.head_block, w.head);
    EXPECT_EQ(l.reply_bytes, w.size);
    EXPECT_STREQ(l.model, w.model);
    EXPECT_EQ(l.nominal_rate_hz, w.rate);
    EXPECT_EQ(cs5LayoutByName(l.name), w.layout);
  }
  EXPECT_EQ(cs5LayoutDescription(Cs5Layout::Ag501x16), "AG501 16 channels (1648-byte replies)");
  EXPECT_EQ(cs5LayoutDescription(Cs5Layout::Ag500), "AG500 12 sensors x 6 transmitters (960-byte replies)");
  EXPECT_FALSE(cs5LayoutByName("ag502"));
}

TEST(Cs5Layout, OtherSizesAreErrorsNamingTheSizeAndTheFourValidOnes) {
  for (std::size_t size : {std::size_t{0}, std::size_t{4}, std::size_t{959}, std::size_t{961}, std::size_t{1000},
                           std::size_t{1647}, std::size_t{2000}, std::size_t{3121}, std::size_t{4000}}) {
    EXPECT_FALSE(cs5LayoutForSize(size));
    std::vector<std::uint8_t> bytes(size + 1);
    try {
      decodeCs5Snapshot(bytes.data(), size);
      FAIL() << "size " << size << " accepted";
    } catch (const FormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr(std::to_string(size) + " bytes"));
      for (const char* valid : {"960", "1248", "1648", "3120"}) EXPECT_THAT(e.what(), HasSubstr(valid));
    }
  }
}

TEST(Cs5Snapshot, AReplyOfAKnownLayoutMustHaveItsSize) {
  std::vector<std::uint8_t> bytes(1648);
  Cs5Snapshot s;
  try {
    decodeCs5Snapshot(bytes.data(), bytes.size(), Cs5Layout::Ag500, s);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("exactly 960 bytes"));
    EXPECT_THAT(e.what(), HasSubstr("found 1648 bytes"));
  }
}

TEST(Cs5Snapshot, EveryLayoutRoundTripsByteForByte) {
  for (std::size_t size : kSizes) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      const std::vector<std::uint8_t> bytes = randomBytes(size, seed * 7919u + static_cast<std::uint32_t>(size));
      const Cs5Snapshot s = decodeCs5Snapshot(bytes.data(), bytes.size());
      EXPECT_EQ(s.info().reply_bytes, size);
      ASSERT_EQ(encodeCs5Snapshot(s), bytes) << "size " << size << " seed " << seed;
    }
  }
}

TEST(Cs5Snapshot, EncodingThenDecodingGivesTheSameFields) {
  Cs5Snapshot s;
  s.layout = Cs5Layout::Ag501x24;
  s.counter = 0x7FFFFFFE;
  s.sweep_recording = true;
  s.sweep_number = 42;
  for (int i = 0; i < 24 * 9; ++i) s.data_s[static_cast<std::size_t>(i)] = 0.25f * static_cast<float>(i) - 3.0f;
  for (int c = 0; c < 24; ++c) {
    const float f = static_cast<float>(c);
    s.pos[static_cast<std::size_t>(c)] = {f, -f, 2 * f, 10 + f, 20 + f, 0.5f, 0};
    s.head[static_cast<std::size_t>(c)] = {f + 0.5f, f, f, f, f, f, 1};
  }
  s.setTaxDist(1.5f);
  s.setAmpOk(0xFFFFFF);
  s.setPosOk(0xF0F0F0);
  s.setSensIsRef(0x3);
  const std::vector<std::uint8_t> bytes = encodeCs5Snapshot(s);
  ASSERT_EQ(bytes.size(), 3120u);
  const Cs5Snapshot d = decodeCs5Snapshot(bytes.data(), bytes.size());
  EXPECT_EQ(d.counter, s.counter);
  EXPECT_TRUE(d.sweep_recording);
  EXPECT_EQ(d.sweep_number, 42u);
  EXPECT_EQ(d.taxDist(), 1.5f);
  EXPECT_EQ(d.ampOk(), 0xFFFFFFu);
  EXPECT_EQ(d.posOk(), 0xF0F0F0u);
  EXPECT_EQ(d.sensIsRef(), 0x3u);
  EXPECT_EQ(std::memcmp(d.data_s.data(), s.data_s.data(), sizeof s.data_s), 0);
  EXPECT_EQ(std::memcmp(d.pos.data(), s.pos.data(), sizeof s.pos), 0);
  EXPECT_EQ(std::memcmp(d.head.data(), s.head.data(), sizeof s.head), 0);
}

// Offsets straight from the spec table for N 12, T 6: cnt 0, sweep 4, dataS 8, dataC
// 8 + 4NT = 296, extra 8 + 8NT = 584, pos 48 + 8NT = 624, end 624 + 28N = 960.
TEST(Cs5Snapshot, DecodesAHandBuiltAg500ReplyAtTheSpecOffsets) {
  std::vector<std::uint8_t> b(960, 0);
  putU32(b, 0, 0x80000000u | 123456u);
  putU32(b, 4, 17);
  for (int c = 0; c < 12; ++c)
    for (int t = 0; t < 6; ++t) {
      putF32(b, 8 + 4 * (6 * c + t), 0.01f * static_cast<float>(10 * c + t) - 0.3f);
      putF32(b, 296 + 4 * (6 * c + t), -7.0f);
    }
  for (int k = 0; k < 10; ++k) putU32(b, 584 + 4 * k, 0xA0u + static_cast<std::uint32_t>(k));
  for (int c = 0; c < 12; ++c)
    for (int k = 0; k < 7; ++k) putF32(b, 624 + 4 * (7 * c + k), 100.0f * static_cast<float>(c) + static_cast<float>(k));
  putF32(b, 8 + 4 * (6 * 4 + 2), std::numeric_limits<float>::quiet_NaN());  // channel 4 unusable
  putF32(b, 624 + 4 * (7 * 9 + 1), std::numeric_limits<float>::quiet_NaN());  // sensor 9: no position

  const Cs5Snapshot s = decodeCs5Snapshot(b.data(), b.size());
  EXPECT_EQ(s.layout, Cs5Layout::Ag500);
  EXPECT_EQ(s.counter, 123456u);
  EXPECT_TRUE(s.sweep_recording);
  EXPECT_EQ(s.sweep_number, 17u);
  EXPECT_EQ(s.data_c[5], -7.0f);
  for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(s.extra[k], 0xA0u + k);

  Frame f;
  f.seq = 99;
  cs5SnapshotToFrame(s, Cs5Ag500Frames::Amplitudes, f);
  EXPECT_EQ(f.seq, 99u);
  EXPECT_EQ(f.kind, FrameKind::Amplitudes);
  EXPECT_TRUE(f.isAg500Amplitudes());
  EXPECT_EQ(f.at(11, 5), 0.01f * 115.0f - 0.3f);
  EXPECT_EQ(f.at(0, 1), 0.01f * 1.0f - 0.3f);
  EXPECT_EQ(f.valid_mask, 0xFFFu & ~(1u << 4));  // amplitudes decide for Amplitudes frames
  EXPECT_EQ(f.poses[3].record.x_mm, 300.0f);
  EXPECT_EQ(f.poses[3].record.extra, 306.0f);
  EXPECT_EQ(f.device.counter, 123456u);
  EXPECT_TRUE(f.device.sweep_recording);
  EXPECT_EQ(f.device.sweep_number, 17u);
  EXPECT_FALSE(f.has_head_poses);

  Frame p;
  cs5SnapshotToFrame(s, Cs5Ag500Frames::Poses, p);
  EXPECT_EQ(p.kind, FrameKind::Poses);
  EXPECT_EQ(p.sensors, 12);
  EXPECT_EQ(p.transmitters, 6);  // the amplitudes stay for the recording
  EXPECT_EQ(p.at(11, 5), f.at(11, 5));
  EXPECT_EQ(p.valid_mask, 0xFFFu & ~(1u << 9));  // positions decide for Poses frames
  EXPECT_EQ(p.poses[11].record.theta_deg, 1104.0f);
}

// N 24, T 9: dataS 8, dataC 872, extra 1736 (TaxDist, ampOK 1740, posOK 1744, SensIsRef 1748),
// pos 1776, head 2448, end 3120.
TEST(Cs5Snapshot, DecodesAHandBuilt24ChannelReplyWithItsHeadBlockAndMasks) {
  std::vector<std::uint8_t> b(3120, 0);
  putU32(b, 0, 77);
  putU32(b, 4, 3);
  for (int i = 0; i < 24 * 9; ++i) putF32(b, 8 + 4 * static_cast<std::size_t>(i), static_cast<float>(i));
  putF32(b, 1736, 12.5f);
  putU32(b, 1740, 0xFFFFFF);
  putU32(b, 1744, 0xFFFFFF & ~(1u << 7));  // sensor 7: the device says no position
  putU32(b, 1748, 0x000003);
  for (int c = 0; c < 24; ++c)
    for (int k = 0; k < 7; ++k) {
      putF32(b, 1776 + 4 * static_cast<std::size_t>(7 * c + k), static_cast<float>(c) + 0.125f * static_cast<float>(k));
      putF32(b, 2448 + 4 * static_cast<std::size_t>(7 * c + k), -static_cast<float>(c) - 0.125f * static_cast<float>(k));
    }
  const Cs5Snapshot s = decodeCs5Snapshot(b.data(), b.size());
  EXPECT_EQ(s.layout, Cs5Layout::Ag501x24);
  EXPECT_EQ(s.counter, 77u);
  EXPECT_FALSE(s.sweep_recording);
  EXPECT_EQ(s.taxDist(), 12.5f);
  EXPECT_EQ(s.sensIsRef(), 3u);

  for (Cs5Ag500Frames use : {Cs5Ag500Frames::Amplitudes, Cs5Ag500Frames::Poses}) {
    Frame f;
    cs5SnapshotToFrame(s, use, f);
    EXPECT_EQ(f.kind, FrameKind::Poses) << "an AG501 layout is never Amplitudes";
    EXPECT_EQ(f.sensors, 24);
    EXPECT_EQ(f.transmitters, 9);
    EXPECT_EQ(f.at(23, 8), 215.0f);
    EXPECT_EQ(f.valid_mask, 0xFFFFFFu & ~(1u << 7));
    EXPECT_EQ(f.poses[23].record.x_mm, 23.0f);
    EXPECT_EQ(f.poses[23].record.extra, 23.75f);
    ASSERT_TRUE(f.has_head_poses);
    EXPECT_EQ(f.head_poses[23].x_mm, -23.0f);
    EXPECT_EQ(f.head_poses[1].rms, -1.625f);
    EXPECT_EQ(f.device.counter, 77u);
    EXPECT_EQ(f.device.sweep_number, 3u);
  }
}

TEST(Cs5Snapshot, Ag501ReplyOf16ChannelsBecomesPosesWithTheAmplitudesKept) {
  std::vector<std::uint8_t> b(1648, 0);
  putU32(b, 0, 5);
  for (int i = 0; i < 16 * 9; ++i) putF32(b, 8 + 4 * static_cast<std::size_t>(i), 1.0f + static_cast<float>(i));
  // dataC 8 + 4 * 144 = 584, extra 1160, pos 1200.
  for (int c = 0; c < 16; ++c) putF32(b, 1200 + 28 * static_cast<std::size_t>(c), static_cast<float>(c));
  putF32(b, 1200 + 28 * 15 + 8, std::numeric_limits<float>::infinity());  // sensor 15's z
  Frame f;
  cs5SnapshotToFrame(decodeCs5Snapshot(b.data(), b.size()), Cs5Ag500Frames::Amplitudes, f);
  EXPECT_EQ(f.kind, FrameKind::Poses);
  EXPECT_EQ(f.sensors, 16);
  EXPECT_EQ(f.at(15, 8), 144.0f);
  EXPECT_EQ(f.poses[15].record.x_mm, 15.0f);
  EXPECT_EQ(f.valid_mask, 0x7FFFu);  // no posOK mask outside the 24-channel layout
}

TEST(Cs5Snapshot, AnAllZeroReplyIsNoSample) {
  std::vector<std::uint8_t> b(960, 0);
  EXPECT_TRUE(isEmptyCs5Reply(b.data(), b.size()));
  b[959] = 1;
  EXPECT_FALSE(isEmptyCs5Reply(b.data(), b.size()));
}

}  // namespace
}  // namespace emalive::protocol
