// The RTC3D codec (protocol/device): packet framing in any split, size limits, data frames of
// every component type in both byte orders, the spec's worked example byte for byte (written
// here by hand, independently of the encoder) and against ematoblender's fixture, and the
// conversion of 6D tools to pose frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_packet.hpp"
#include "protocol/device/rtc3d_poses.hpp"
#include "protocol/format_error.hpp"
#include "protocol/pose_angles.hpp"

namespace emalive::protocol::rtc3d {
namespace {

using ::testing::HasSubstr;

// ---- hand-written big-endian writes (independent of rtc3d_bytes.hpp) ----
void be32(Bytes& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}
void be64(Bytes& b, std::uint64_t v) {
  for (int s = 56; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}
std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
float fromBits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
Bytes hex(const char* h) {
  Bytes b;
  for (std::size_t i = 0; h[i] && h[i + 1]; i += 2) b.push_back(static_cast<std::uint8_t>(std::stoul(std::string(h + i, 2), nullptr, 16)));
  return b;
}

std::vector<PacketView> splitAll(PacketSplitter& s, const Bytes& bytes, std::vector<Bytes>& payloads, std::size_t piece) {
  std::vector<PacketView> out;
  for (std::size_t at = 0; at < bytes.size(); at += piece)
    s.feed(bytes.data() + at, std::min(piece, bytes.size() - at), [&](const PacketView& p) {
      out.push_back(p);
      payloads.emplace_back(p.payload, p.payload + p.payload_size);
    });
  return out;
}

TEST(Rtc3dPacket, HeaderIsBigEndianWithTheSizeIncludingTheHeader) {
  const Bytes p = encodeTextPacket(PacketType::Command, "Bye");
  Bytes want;
  be32(want, 8 + 4);
  be32(want, 1);
  for (char c : std::string("Bye")) want.push_back(static_cast<std::uint8_t>(c));
  want.push_back(0);
  EXPECT_EQ(p, want);
  EXPECT_EQ(encodeEmptyPacket(PacketType::NoData), hex("0000000800000004"));
}

TEST(Rtc3dPacket, TextIsReadUpToTheNulOrTheSizeWithoutRequiringTheNul) {
  const std::uint8_t with_nul[] = {'S', 'e', 'n', 'd', 0, 'x'};
  const std::uint8_t without[] = {'S', 'e', 'n', 'd'};
  EXPECT_EQ(packetText(with_nul, sizeof with_nul), "Send");
  EXPECT_EQ(packetText(without, sizeof without), "Send");
  EXPECT_EQ(packetText(without, 0), "");
}

TEST(Rtc3dPacket, SplitterReassemblesPacketsFromAnySplit) {
  Bytes stream;
  std::vector<Bytes> sent;
  std::mt19937 rng(7);
  for (int k = 0; k < 60; ++k) {
    Bytes payload(static_cast<std::size_t>(rng() % 700), 0);
    for (auto& b : payload) b = static_cast<std::uint8_t>(rng());
    const Bytes p = encodePacket(static_cast<std::uint32_t>(k % 7), payload.data(), payload.size());
    stream.insert(stream.end(), p.begin(), p.end());
    sent.push_back(payload);
  }
  for (std::size_t piece : {std::size_t(1), std::size_t(3), std::size_t(7), std::size_t(8), std::size_t(9), std::size_t(500),
                            stream.size()}) {
    PacketSplitter s;
    std::vector<Bytes> got;
    const std::vector<PacketView> views = splitAll(s, stream, got, piece);
    ASSERT_EQ(got, sent) << "pieces of " << piece;
    for (std::size_t k = 0; k < views.size(); ++k) EXPECT_EQ(views[k].type, k % 7);
    EXPECT_EQ(s.bufferedBytes(), 0u);
    EXPECT_EQ(s.packets(), sent.size());
    EXPECT_EQ(s.bytesConsumed(), stream.size());
  }
}

TEST(Rtc3dPacket, SplitterHoldsAPartialPacketUntilItIsComplete) {
  const Bytes p = encodeTextPacket(PacketType::Xml, "<RT_Parameters/>");
  PacketSplitter s;
  int n = 0;
  s.feed(p.data(), 5, [&](const PacketView&) { ++n; });
  EXPECT_EQ(s.pendingPacketSize(), 0u);  // header incomplete
  s.feed(p.data() + 5, 10, [&](const PacketView&) { ++n; });
  EXPECT_EQ(s.pendingPacketSize(), p.size());
  EXPECT_EQ(s.bufferedBytes(), 15u);
  EXPECT_EQ(n, 0);
  s.feed(p.data() + 15, p.size() - 15, [&](const PacketView& v) {
    ++n;
    EXPECT_EQ(v.type, 2u);
    EXPECT_EQ(packetText(v), "<RT_Parameters/>");
  });
  EXPECT_EQ(n, 1);
}

TEST(Rtc3dPacket, SplitterRejectsASizeBelowEightNamingTheSizeAndOffset) {
  Bytes bytes = encodeTextPacket(PacketType::Command, "Version 1.0");
  const std::size_t second = bytes.size();
  be32(bytes, 7);
  be32(bytes, 1);
  PacketSplitter s;
  int packets = 0;
  try {
    s.feed(bytes.data(), bytes.size(), [&](const PacketView&) { ++packets; });
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.offset(), std::optional<std::uint64_t>(second));
    EXPECT_THAT(e.what(), HasSubstr("size 7"));
    EXPECT_THAT(e.what(), HasSubstr("from 8 to 50000"));
  }
  EXPECT_EQ(packets, 1);
  EXPECT_TRUE(s.failed());
  s.feed(bytes.data(), second, [&](const PacketView&) { ++packets; });  // ignored until reset
  EXPECT_EQ(packets, 1);
  s.reset();
  s.feed(bytes.data(), second, [&](const PacketView&) { ++packets; });
  EXPECT_EQ(packets, 2);
}

TEST(Rtc3dPacket, SplitterAcceptsFiftyThousandBytesAndRejectsOneMore) {
  Bytes ok(50000 - 8, 0x41);
  const Bytes p = encodePacket(PacketType::C3dFile, ok);
  PacketSplitter s;
  int n = 0;
  s.feed(p.data(), p.size(), [&](const PacketView& v) { n += v.payload_size == ok.size(); });
  EXPECT_EQ(n, 1);
  Bytes big;
  be32(big, 50001);
  be32(big, 3);
  // The error comes with the header alone, in pieces: no need to wait for 50,001 bytes.
  s.feed(big.data(), 3, [&](const PacketView&) { ++n; });
  try {
    s.feed(big.data() + 3, 5, [&](const PacketView&) { ++n; });
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("size 50001"));
    EXPECT_EQ(e.offset(), std::optional<std::uint64_t>(50000));
  }
}

// ---- data frames ----

DataFrame everyComponentType() {
  DataFrame f;
  Component c3;
  c3.type = 1;
  c3.frame_number = 11;
  c3.timestamp_us = 0x0102030405060708ull;
  c3.markers = {{1.5f, -2.25f, 3.0f, kReliabilityNotAvailable}, {fromBits(0xFFFFFFFF), fromBits(0xFFFFFFFF), fromBits(0xFFFFFFFF), 999.0f}};
  Component an;
  an.type = 2;
  an.frame_number = 12;
  an.timestamp_us = 5;
  an.analog = {0.5f, -1e-3f, fromBits(0x7FC00001)};
  Component fo;
  fo.type = 3;
  fo.frame_number = 13;
  fo.timestamp_us = 6;
  fo.plates = {{1, 2, 3, 4, 5, 6}, {-1, -2, -3, -4, -5, -6}};
  Component six;
  six.type = 4;
  six.frame_number = 0xFFFFFFFFu;
  six.timestamp_us = 64662500;
  six.tools = {{1, 0, 0, 0, 10, 20, 30, 0.25f}, Tool6d::missing(), {0.5f, 0.5f, 0.5f, 0.5f, -1, -2, -3, 0}};
  Component ev;
  ev.type = 5;
  ev.frame_number = 15;
  ev.timestamp_us = 7;
  ev.events = {{42, 0x1122334455667788ull, {1, 2, 0xFFFFFFFFu}}};
  Component unknown;
  unknown.type = 77;
  unknown.frame_number = 16;
  unknown.timestamp_us = 8;
  unknown.raw = {1, 2, 3};
  Component empty6;
  empty6.type = 4;
  f.components = {c3, an, fo, six, ev, unknown, empty6};
  return f;
}

void expectSameBits(const DataFrame& a, const DataFrame& b) {
  ASSERT_EQ(a.components.size(), b.components.size());
  EXPECT_EQ(encodeDataFrame(a, ByteOrder::BigEndian), encodeDataFrame(b, ByteOrder::BigEndian));
  for (std::size_t k = 0; k < a.components.size(); ++k) {
    EXPECT_EQ(a.components[k].type, b.components[k].type);
    EXPECT_EQ(a.components[k].frame_number, b.components[k].frame_number);
    EXPECT_EQ(a.components[k].timestamp_us, b.components[k].timestamp_us);
  }
}

TEST(Rtc3dDataFrame, EveryComponentTypeRoundTripsInBothByteOrders) {
  const DataFrame f = everyComponentType();
  for (ByteOrder o : {ByteOrder::BigEndian, ByteOrder::LittleEndian}) {
    const Bytes b = encodeDataFrame(f, o);
    const DataFrame back = decodeDataFrame(b.data(), b.size(), o);
    expectSameBits(f, back);
    EXPECT_EQ(encodeDataFrame(back, o), b);
    const Component& six = back.components[3];
    EXPECT_EQ(six.frame_number, 0xFFFFFFFFu);
    EXPECT_FALSE(six.tools[0].isMissing());
    EXPECT_TRUE(six.tools[1].isMissing());
    EXPECT_EQ(six.tools[2].z_mm, -3.0f);
    EXPECT_TRUE(back.components[0].markers[1].isMissing());
    EXPECT_EQ(back.components[1].analog.size(), 3u);
    EXPECT_EQ(bits(back.components[1].analog[2]), 0x7FC00001u);  // NaN payloads survive
    EXPECT_EQ(back.components[2].plates[1].mz, -6.0f);
    EXPECT_EQ(back.components[4].events[0].time_us, 0x1122334455667788ull);
    EXPECT_EQ(back.components[4].events[0].params[2], 0xFFFFFFFFu);
    EXPECT_EQ(back.components[5].raw, (Bytes{1, 2, 3}));
    EXPECT_TRUE(back.components[6].tools.empty());
    ASSERT_NE(back.find(ComponentType::Tool6d), nullptr);
    EXPECT_EQ(back.find(ComponentType::Tool6d)->frame_number, 0xFFFFFFFFu);
  }
  const Bytes be = encodeDataFrame(f, ByteOrder::BigEndian), le = encodeDataFrame(f, ByteOrder::LittleEndian);
  EXPECT_EQ(be.size(), le.size());
  EXPECT_NE(be, le);
  EXPECT_EQ(be[3], 7);  // component count, big-endian
  EXPECT_EQ(le[0], 7);
}

// The spec's worked example (ematoblender's fixture): 1 component of 536 bytes (20 + 4 + 16 x
// 32), type 6D, frame 25865, timestamp 64,662,500 us, 16 tools, tool 5 all 0xFF. Tool 4 holds
// the fixture's own bytes; the other tools are plausible poses.
struct WorkedExample {
  Bytes packet;  // hand-written
  DataFrame frame;
};

WorkedExample workedExample() {
  WorkedExample w;
  Component c;
  c.type = 4;
  c.frame_number = 25865;
  c.timestamp_us = 64662500;
  for (int i = 0; i < 16; ++i) {
    const double a = 0.1 * i;
    Tool6d t{static_cast<float>(std::cos(a)), 0, static_cast<float>(std::sin(a)), 0, 10.0f * i, -5.0f - i, 100.0f + 0.5f * i, 0.01f * i};
    if (i == 4)
      t = {fromBits(0x3f71389b), fromBits(0xbd61bb90), fromBits(0xbea91b82), fromBits(0x33000000),
           fromBits(0x42af7708), fromBits(0xc1e611e8), fromBits(0xc2d16b07), fromBits(0x00000000)};
    if (i == 5) t = Tool6d::missing();
    c.tools.push_back(t);
  }
  w.frame.components.push_back(c);
  Bytes& b = w.packet;
  be32(b, 8 + 4 + 536);
  be32(b, 3);
  be32(b, 1);          // components
  be32(b, 536);        // component size
  be32(b, 4);          // 6D
  be32(b, 25865);      // frame number
  be64(b, 64662500);   // timestamp, us
  be32(b, 16);         // tools
  for (const Tool6d& t : c.tools)
    for (float v : {t.q0, t.qx, t.qy, t.qz, t.x_mm, t.y_mm, t.z_mm, t.rms_error}) be32(b, bits(v));
  return w;
}

TEST(Rtc3dDataFrame, WorkedExampleEncodesToTheHandWrittenBytesAndDecodesBack) {
  const WorkedExample w = workedExample();
  ASSERT_EQ(w.packet.size(), 548u);
  EXPECT_EQ(encodeDataFramePacket(w.frame, ByteOrder::BigEndian), w.packet);
  PacketSplitter s;
  int n = 0;
  s.feed(w.packet.data(), w.packet.size(), [&](const PacketView& p) {
    ++n;
    ASSERT_EQ(p.type, 3u);
    const DataFrame d = decodeDataFrame(p.payload, p.payload_size, ByteOrder::BigEndian);
    ASSERT_EQ(d.components.size(), 1u);
    const Component& c = d.components[0];
    EXPECT_EQ(c.type, 4u);
    EXPECT_EQ(c.frame_number, 25865u);
    EXPECT_EQ(c.timestamp_us, 64662500u);
    ASSERT_EQ(c.tools.size(), 16u);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(c.tools[static_cast<std::size_t>(i)].isMissing(), i == 5) << "tool " << i;
    const Frame f = poseFrameFromDataFrame(d);
    EXPECT_EQ(f.sensors, 16);
    EXPECT_EQ(f.device.counter, 25865u);
    EXPECT_EQ(f.device.timestamp_us, 64662500u);
    EXPECT_DOUBLE_EQ(f.t_device_s, 64.6625);
    EXPECT_EQ(f.valid_mask, 0xFFFFu & ~(1u << 5));
    EXPECT_TRUE(std::isnan(f.poses[5].record.x_mm));
    EXPECT_FALSE(f.poses[5].has_rotation);
    EXPECT_FLOAT_EQ(f.poses[4].record.x_mm, 87.73248f);
    EXPECT_FLOAT_EQ(f.poses[4].record.y_mm, -28.758743f);
    EXPECT_FLOAT_EQ(f.poses[4].record.z_mm, -104.70904f);
  });
  EXPECT_EQ(n, 1);
}

// ematoblender's scripts/ema_io/rtc3d_parser.py carries the fixture as the literal `b` in main()
// (the payload without the packet header). Its first 28 bytes and tools 4 and 5 are copied here;
// the literal is 545 bytes where 540 are due (bytes are duplicated inside tools 3, 10 and 11 and
// missing from tool 0), so only those intact parts are compared.
TEST(Rtc3dDataFrame, WorkedExampleMatchesTheIntactPartsOfEmatoblendersFixture) {
  const Bytes header = hex("000000010000021800000004000065090000000003daabe400000010");
  const Bytes tool4 = hex("3f71389bbd61bb90bea91b823300000042af7708c1e611e8c2d16b0700000000");
  const Bytes payload = encodeDataFrame(workedExample().frame, ByteOrder::BigEndian);
  ASSERT_EQ(payload.size(), 540u);
  EXPECT_EQ(Bytes(payload.begin(), payload.begin() + 28), header);
  EXPECT_EQ(Bytes(payload.begin() + 28 + 4 * 32, payload.begin() + 28 + 5 * 32), tool4);
  EXPECT_EQ(Bytes(payload.begin() + 28 + 5 * 32, payload.begin() + 28 + 6 * 32), Bytes(32, 0xFF));
}

TEST(Rtc3dDataFrame, AComponentSizeThatDisagreesWithItsItemsNamesOffsetExpectedAndFound) {
  Bytes b = encodeDataFrame(workedExample().frame, ByteOrder::BigEndian);
  // Component size 504 while it holds 16 items (the wrong-size fault of the fake device), with
  // the packet's size intact.
  b[4 + 2] = 0x01;
  b[4 + 3] = 0xF8;
  try {
    decodeDataFrame(b.data(), b.size(), ByteOrder::BigEndian);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.offset(), std::optional<std::uint64_t>(8 + 4));  // in the packet
    EXPECT_THAT(e.expected(), HasSubstr("size 536"));
    EXPECT_THAT(e.expected(), HasSubstr("16 items"));
    EXPECT_EQ(e.found(), "size 504");
  }
}

TEST(Rtc3dDataFrame, TruncatedOrPaddedPayloadsAreErrors) {
  const Bytes b = encodeDataFrame(everyComponentType(), ByteOrder::LittleEndian);
  for (std::size_t n : {std::size_t(0), std::size_t(3), std::size_t(4 + 19), b.size() - 1})
    EXPECT_THROW(decodeDataFrame(b.data(), n, ByteOrder::LittleEndian), FormatError) << n << " bytes";
  Bytes padded = b;
  padded.push_back(0);
  try {
    decodeDataFrame(padded.data(), padded.size(), ByteOrder::LittleEndian);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_THAT(e.found(), HasSubstr("1 more bytes"));
  }
  // The wrong byte order: the count reads as a huge number, refused before allocating.
  try {
    decodeDataFrame(b.data(), b.size(), ByteOrder::BigEndian);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_THAT(e.found(), HasSubstr("components"));
  }
}

// ---- tools -> poses ----

TEST(Rtc3dPoses, ToolsBecomePosesWithTheCoilAxisOfLocalZ) {
  const double half = 0.5 * 60.0 / kDegPerRad;  // 60 deg about +x: local z -> (0, -sin 60, cos 60)
  Tool6d t{static_cast<float>(std::cos(half)), static_cast<float>(std::sin(half)), 0, 0, 1, 2, 3, 0.5f};
  const DevicePose p = poseFromTool(t);
  ASSERT_TRUE(p.has_rotation);
  const Vec3 axis = axisFromAngles(p.record.phi_deg, p.record.theta_deg);
  EXPECT_NEAR(axis[0], 0, 1e-6);
  EXPECT_NEAR(axis[1], -std::sin(60 / kDegPerRad), 1e-6);
  EXPECT_NEAR(axis[2], 0.5, 1e-6);
  EXPECT_EQ(p.record.rms, 0.5f);
  EXPECT_EQ(p.record.extra, 0.0f);
  EXPECT_EQ(p.q_wxyz[1], t.qx);
}

TEST(Rtc3dPoses, MissingNonFiniteOrZeroQuaternionToolsAreNaNAndInvalid) {
  Component c;
  c.type = 4;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.tools = {Tool6d::missing(), {nan, 0, 0, 0, 1, 2, 3, 0}, {1, 0, 0, 0, nan, 2, 3, 0}, {0, 0, 0, 0, 0, 0, 0, 0},
             {1, 0, 0, 0, 1, 2, 3, nan}};
  DataFrame d;
  d.components = {c};
  const Frame f = poseFrameFromDataFrame(d);
  EXPECT_EQ(f.valid_mask, 1u << 4);  // an unknown rms is no reason to drop a pose
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isnan(f.poses[static_cast<std::size_t>(i)].record.x_mm)) << i;
    EXPECT_FALSE(f.poses[static_cast<std::size_t>(i)].has_rotation) << i;
  }
}

TEST(Rtc3dPoses, MoreThan24ToolsOrNo6dComponentIsAnError) {
  Component c;
  c.type = 4;
  c.tools.assign(25, Tool6d{1, 0, 0, 0, 0, 0, 0, 0});
  DataFrame d;
  d.components = {c};
  EXPECT_THROW(poseFrameFromDataFrame(d), FormatError);
  d.components[0].type = 1;
  EXPECT_THROW(poseFrameFromDataFrame(d), FormatError);
}

TEST(Rtc3dPoses, FramesBecomeToolsWithTheirQuaternionOrTheAxisOfPhiTheta) {
  Frame f = Frame::posesFrame(3);
  f.poses[0].record = {1, 2, 3, 30, 45, 0.1f, 0};
  f.poses[1].record = {4, 5, 6, 0, 0, 0, 0};
  f.poses[1].q_wxyz = {0, 1, 0, 0};
  f.poses[1].has_rotation = true;
  f.poses[2].record = {7, 8, 9, 0, 0, 0, 0};
  f.valid_mask = 0b011;  // sensor 2 invalid
  const Component c = toolComponentFromFrame(f, 9, 10);
  ASSERT_EQ(c.tools.size(), 3u);
  const DevicePose back = poseFromTool(c.tools[0]);
  EXPECT_NEAR(back.record.phi_deg, 30, 1e-4);
  EXPECT_NEAR(back.record.theta_deg, 45, 1e-4);
  EXPECT_EQ(back.record.x_mm, 1.0f);
  EXPECT_EQ(c.tools[1].qx, 1.0f);
  EXPECT_TRUE(c.tools[2].isMissing());
}

}  // namespace
}  // namespace emalive::protocol::rtc3d
