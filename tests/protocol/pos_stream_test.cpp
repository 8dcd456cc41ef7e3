// PosStreamReader / PosStreamWriter on AG500 .pos and AG50x .pos: real files, byte-exact
// rewrites, V001-V003 headers, bad input.
#include <gtest/gtest.h>

#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "tests/protocol/formats_test_util.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using protocol::PosRecord;
using protocol::PosStreamReader;
using protocol::PosStreamWriter;
using protocol::SweepFormat;
using protocol::SweepHeader;

void copyPos(const std::string& from, const std::string& to, PosStreamReader& r) {
  PosStreamWriter w(to, r.header());
  std::vector<PosRecord> f(r.header().channels);
  while (r.next(f.data())) w.write(f.data());
  w.close();
  (void)from;
}

TEST(PosStream, ReadsTheRealAg500PosWithOnlyChannelOneComputed) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.pos");
  auto path = (sharedDataDir() / "ag500-tapadm-demo/0001.pos").string();
  std::string bytes = readBytes(path);
  PosStreamReader r(path);
  EXPECT_EQ(r.header().format, SweepFormat::Ag500Pos);
  EXPECT_EQ(r.header().channels, 12);
  EXPECT_EQ(r.header().samples.value_or(0), 250u);
  std::vector<PosRecord> f(12);
  int s = 0;
  while (r.next(f.data())) {
    float x;
    std::memcpy(&x, bytes.data() + 4 * (84 * s), 4);
    EXPECT_EQ(f[0].x_mm, x);
    EXPECT_TRUE(std::isfinite(f[0].x_mm) && std::isfinite(f[0].theta_deg) && std::isfinite(f[0].rms));
    EXPECT_TRUE(f[0].extra == 0.0f || f[0].extra == 1.0f);  // TAPADM exit flag
    for (int c = 1; c < 12; ++c) EXPECT_TRUE(std::isnan(f[c].x_mm) && std::isnan(f[c].extra)) << c;
    ++s;
  }
  EXPECT_EQ(s, 250);
}

TEST(PosStream, RewritesTheRealAg500PosByteForByteNaNsIncluded) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.pos");
  auto path = (sharedDataDir() / "ag500-tapadm-demo/0001.pos").string();
  TempDir dir;
  PosStreamReader r(path);
  copyPos(path, (dir / "c.pos").string(), r);
  EXPECT_EQ(readBytes(dir / "c.pos"), readBytes(path));
}

TEST(PosStream, ReadsTheRealAg501SweepsHeaderAndData) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  auto path = (sharedDataDir() / "ag501-greek/0021.pos").string();
  PosStreamReader r(path);
  const SweepHeader& h = r.header();
  EXPECT_EQ(h.format, SweepFormat::Ag50xPos);
  EXPECT_EQ(h.version, 3);
  EXPECT_EQ(h.channels, 16);
  EXPECT_EQ(h.rate_hz, 250);
  EXPECT_EQ(h.header_bytes, 402u);
  EXPECT_EQ(h.samples.value_or(0), (2249810u - 402u) / 448u);
  ASSERT_GE(h.keys.size(), 3u);
  EXPECT_EQ(h.keys[0], (std::pair<std::string, std::string>{"NumberOfChannels", "16"}));
  EXPECT_EQ(h.keys[1], (std::pair<std::string, std::string>{"SamplingFrequencyHz", "250"}));
  ASSERT_NE(protocol::findKey(h, "recorded"), nullptr);
  EXPECT_EQ(*protocol::findKey(h, "recorded"), "2016-11-21T17:54:58.502");
  EXPECT_EQ(h.keys.back().first, "normpos.FIR_kaiserd_P_40_50_60_250");
  std::vector<PosRecord> f(16);
  ASSERT_TRUE(r.next(f.data()));
  std::string bytes = readBytes(path);
  float x;
  std::memcpy(&x, bytes.data() + 402, 4);
  EXPECT_EQ(f[0].x_mm, x);
  for (int c = 8; c < 16; ++c) EXPECT_EQ(f[c].x_mm, 0.0f);  // channels 9-16 empty
}

TEST(PosStream, RewritesBothRealAg501SweepsByteForByte) {
  for (const char* name : {"ag501-greek/0021.pos", "ag501-greek/0022.pos"}) {
    EMALIVE_REQUIRE_SHARED_FILE(name);
    auto path = (sharedDataDir() / name).string();
    TempDir dir;
    PosStreamReader r(path);
    // A fresh header with only the keys (no stated size) must give the same bytes too: Carstens
    // pads with exactly one NUL.
    SweepHeader h = r.header();
    h.header_bytes = 0;
    PosStreamWriter w((dir / "c.pos").string(), h);
    std::vector<PosRecord> f(h.channels);
    while (r.next(f.data())) w.write(f.data());
    w.close();
    EXPECT_EQ(readBytes(dir / "c.pos"), readBytes(path)) << name;
  }
}

std::string v00Header(char version, const std::string& lines, std::size_t size, char pad_last) {
  std::string body = lines;
  std::string head = std::string("AG50xDATA_V00") + version + "\n";
  char digits[16];
  std::snprintf(digits, sizeof digits, "%08zu\n", size);
  std::string h = head + digits + body;
  h.resize(size, '\0');
  if (pad_last) h[size - 1] = pad_last;
  return h;
}

TEST(PosStream, ReadsV001AndV002Headers) {
  TempDir dir;
  std::vector<PosRecord> recs;
  for (int s = 0; s < 5; ++s)
    for (int c = 0; c < 8; ++c) recs.push_back(syntheticRecord(s, c));
  std::string data(reinterpret_cast<const char*>(recs.data()), recs.size() * sizeof(PosRecord));
  // V002 as the Java reader expects: size 70, NUL then 0x1A padding.
  writeBytes(dir / "v2.pos", v00Header('2', "NumberOfChannels=8\nSamplingFrequencyHz=250\n", 70, '\x1A') + data);
  writeBytes(dir / "v1.pos", v00Header('1', "NumberOfChannels=8\nSamplingFrequencyHz=200\n", 128, 0) + data);
  for (auto [file, version, rate] : {std::tuple{"v2.pos", 2, 250.0}, std::tuple{"v1.pos", 1, 200.0}}) {
    PosStreamReader r((dir / file).string());
    EXPECT_EQ(r.header().version, version);
    EXPECT_EQ(r.header().rate_hz, rate);
    EXPECT_EQ(r.header().channels, 8);
    EXPECT_EQ(r.header().keys.size(), 2u);
    std::vector<PosRecord> f(8);
    for (int s = 0; s < 5; ++s) {
      ASSERT_TRUE(r.next(f.data()));
      EXPECT_EQ(std::memcmp(f.data(), recs.data() + 8 * s, sizeof(PosRecord) * 8), 0);
    }
    EXPECT_FALSE(r.next(f.data()));
  }
  // Rewriting a V002 file gives V003.
  PosStreamReader r((dir / "v2.pos").string());
  copyPos("", (dir / "v3.pos").string(), r);
  EXPECT_EQ(readBytes(dir / "v3.pos").substr(0, 15), "AG50xDATA_V003\n");
  PosStreamReader r3((dir / "v3.pos").string());
  EXPECT_EQ(r3.header().version, 3);
  EXPECT_EQ(r3.header().samples.value_or(0), 5u);
}

TEST(PosStream, GeneratedAg50xRoundTripPreservesNaN) {
  TempDir dir;
  SweepHeader h;
  h.format = SweepFormat::Ag50xPos;
  h.channels = 5;
  h.transmitters = 0;
  h.rate_hz = 250;
  std::vector<PosRecord> all;
  {
    PosStreamWriter w((dir / "g.pos").string(), h);
    for (int s = 0; s < 30; ++s) {
      std::vector<PosRecord> f;
      for (int c = 0; c < 5; ++c) f.push_back(syntheticRecord(s, c));
      if (s == 7) f[2].y_mm = std::nanf("");
      w.write(f.data());
      all.insert(all.end(), f.begin(), f.end());
    }
  }  // the destructor closes
  PosStreamReader r((dir / "g.pos").string());
  EXPECT_EQ(r.header().channels, 5);
  EXPECT_EQ(*protocol::findKey(r.header(), "NumberOfChannels"), "5");
  std::vector<PosRecord> f(5);
  for (int s = 0; s < 30; ++s) {
    ASSERT_TRUE(r.next(f.data()));
    EXPECT_EQ(std::memcmp(f.data(), all.data() + 5 * s, sizeof(PosRecord) * 5), 0) << s;
  }
  EXPECT_TRUE(std::isnan(all[7 * 5 + 2].y_mm));
}

TEST(PosStream, RejectsInfNamingOffsetSampleChannelAndField) {
  TempDir dir;
  std::vector<PosRecord> recs(12 * 3);
  for (int i = 0; i < 36; ++i) recs[i] = syntheticRecord(i / 12, i % 12);
  recs[12 * 2 + 3].theta_deg = -INFINITY;
  writeBytes(dir / "i.pos", std::string(reinterpret_cast<const char*>(recs.data()), recs.size() * 28));
  expectFormatError(
      [&] {
        PosStreamReader r((dir / "i.pos").string());
        std::vector<PosRecord> f(12);
        while (r.next(f.data())) {
        }
      },
      {"at byte " + std::to_string(336 * 2 + 28 * 3 + 16), "sample 2", "channel 4", "theta", "-Inf"});
}

TEST(PosStream, RejectsTruncatedAndLyingFiles) {
  TempDir dir;
  writeBytes(dir / "t.pos", std::string(336 * 2 + 10, '\0'));
  expectFormatError([&] { PosStreamReader r((dir / "t.pos").string()); }, {"at byte 672", "336 bytes", "10 trailing"});
  std::string h = v00Header('3', "NumberOfChannels=2\nSamplingFrequencyHz=250\n", 80, 0);
  writeBytes(dir / "a.pos", h + std::string(56 * 3 + 1, '\0'));
  expectFormatError([&] { PosStreamReader r((dir / "a.pos").string()); }, {"at byte " + std::to_string(80 + 56 * 3), "1 trailing"});
  std::string lie = h;
  lie.replace(15, 8, "00001000");
  writeBytes(dir / "lie.pos", lie + std::string(56, '\0'));
  expectFormatError([&] { PosStreamReader r((dir / "lie.pos").string()); }, {"at byte 15", "at most the file size 136"});
  writeBytes(dir / "nokey.pos", v00Header('3', "SamplingFrequencyHz=250\n", 64, 0));
  expectFormatError([&] { PosStreamReader r((dir / "nokey.pos").string()); }, {"NumberOfChannels"});
  writeBytes(dir / "garbage.pos", v00Header('3', "NumberOfChannels=2\nthis line has no equals\n", 96, 0));
  expectFormatError([&] { PosStreamReader r((dir / "garbage.pos").string()); }, {"at byte 43", "key=value"});
  writeBytes(dir / "count.pos", v00Header('3', "NumberOfChannels=two\n", 64, 0));
  expectFormatError([&] { PosStreamReader r((dir / "count.pos").string()); }, {"at byte 24", "NumberOfChannels between"});
  writeBytes(dir / "magic.pos", "AG50xDATA_V0003\n" + std::string(100, '\0'));
  expectFormatError([&] { PosStreamReader r((dir / "magic.pos").string(), SweepFormat::Ag50xPos); }, {"at byte 0", "magic"});
}

// Issue 14: a signed header size and absurd sampling rates were accepted.
TEST(PosStream, RejectsASignedHeaderSizeAndRatesOutsideTheSaneRange) {
  TempDir dir;
  std::string h = v00Header('3', "NumberOfChannels=2\nSamplingFrequencyHz=250\n", 80, 0);
  std::string plus = h;
  plus.replace(15, 8, "+0000080");
  writeBytes(dir / "plus.pos", plus + std::string(56, '\0'));
  expectFormatError([&] { PosStreamReader r((dir / "plus.pos").string()); }, {"at byte 15", "8 decimal digits", "+0000080"});
  for (const char* rate : {"1e-308", "0.05", "1e300", "200000", "inf", "-250"}) {
    const std::string file = std::string("rate_") + (rate[0] == '-' ? "neg" : rate) + ".pos";
    writeBytes(dir / file, v00Header('3', std::string("NumberOfChannels=2\nSamplingFrequencyHz=") + rate + "\n", 80, 0) +
                               std::string(56, '\0'));
    expectFormatError([&] { PosStreamReader r((dir / file).string()); }, {"at byte 43", "SamplingFrequencyHz between 0.1 and 100000", rate});
  }
  writeBytes(dir / "ok.pos", v00Header('3', "NumberOfChannels=2\nSamplingFrequencyHz=1250\n", 80, 0) + std::string(56, '\0'));
  EXPECT_EQ(PosStreamReader((dir / "ok.pos").string()).header().rate_hz, 1250.0);
}

TEST(PosStream, Ag500PosWriterNeedsTwelveChannels) {
  TempDir dir;
  SweepHeader h;
  h.format = SweepFormat::Ag500Pos;
  h.channels = 16;
  expectFormatError([&] { PosStreamWriter w((dir / "x.pos").string(), h); }, {"12 channels"});
}

}  // namespace
}  // namespace emalive::test
