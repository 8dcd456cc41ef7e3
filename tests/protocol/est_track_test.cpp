// EST_Track: binary (both byte orders) and ASCII round trips with names, mngu0-style channels,
// bad input.
#include <gtest/gtest.h>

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

std::vector<PosRecord> writeEst(const std::string& path, const protocol::PosWriteOptions& o, bool announce) {
  SweepHeader h;
  h.format = SweepFormat::EstTrack;
  h.channels = 3;
  h.rate_hz = 200;
  h.channel_names = {"T1", "jaw", "upper lip"};
  if (announce) h.samples = 25;
  std::vector<PosRecord> all;
  PosStreamWriter w(path, h, o);
  for (int s = 0; s < 25; ++s) {
    std::vector<PosRecord> f{syntheticRecord(s, 0), syntheticRecord(s, 1), syntheticRecord(s, 2)};
    if (s == 3) f[0].x_mm = std::nanf("");
    w.write(f.data());
    all.insert(all.end(), f.begin(), f.end());
  }
  w.close();
  return all;
}

void expectSame(const std::vector<PosRecord>& want, PosStreamReader& r) {
  std::vector<PosRecord> f(r.header().channels);
  for (std::size_t s = 0; s < want.size() / f.size(); ++s) {
    ASSERT_TRUE(r.next(f.data())) << s;
    for (std::size_t c = 0; c < f.size(); ++c) {
      const float* x = &f[c].x_mm;
      const float* y = &want[s * f.size() + c].x_mm;
      for (int k = 0; k < 7; ++k) {
        if (std::isnan(y[k])) EXPECT_TRUE(std::isnan(x[k]));
        else EXPECT_EQ(x[k], y[k]) << "sample " << s << " channel " << c << " field " << k;
      }
    }
  }
  EXPECT_FALSE(r.next(f.data()));
}

TEST(EstTrack, RoundTripsBinaryAsciiAndBothByteOrders) {
  TempDir dir;
  for (int variant = 0; variant < 4; ++variant) {
    protocol::PosWriteOptions o;
    o.est_ascii = variant == 2;
    o.est_big_endian = variant == 1;
    std::string path = (dir / ("t" + std::to_string(variant) + ".ema")).string();
    auto want = writeEst(path, o, variant != 3);
    PosStreamReader r(path);
    EXPECT_EQ(r.header().format, SweepFormat::EstTrack);
    EXPECT_EQ(r.header().channels, 3);
    EXPECT_EQ(r.header().rate_hz, 200);
    EXPECT_EQ(r.header().samples.value_or(0), 25u);
    EXPECT_EQ(r.header().channel_names, (std::vector<std::string>{"T1", "jaw", "upper_lip"}));
    std::string bytes = readBytes(path);
    EXPECT_NE(bytes.find(variant == 2 ? "DataType ascii" : variant == 1 ? "ByteOrder 10" : "ByteOrder 01"), std::string::npos);
    EXPECT_NE(bytes.find("Channel_0 T1_px\n"), std::string::npos);
    EXPECT_NE(bytes.find("Channel_20 upper_lip_extra\n"), std::string::npos);
    expectSame(want, r);
  }
}

TEST(EstTrack, ReadsMngu0StyleTracksWithNormalsBreaksAndExtraChannels) {
  TempDir dir;
  // 2 sensors: T1 with px py pz nx ny nz, ref with px py pz only; plus an unrelated channel.
  std::string h =
      "EST_File Track\nDataType binary\nByteOrder 10\nNumFrames 3\nNumChannels 10\nEqualSpace 1\n"
      "BreaksPresent true\nCommentChar ;\n\nChannel_0 T1_px\nChannel_1 T1_py\nChannel_2 T1_pz\n"
      "Channel_3 T1_nx\nChannel_4 T1_ny\nChannel_5 T1_nz\nChannel_6 ref_px\nChannel_7 ref_py\n"
      "Channel_8 ref_pz\nChannel_9 audio_level\nEST_Header_End\n";
  std::vector<float> v;
  for (int s = 0; s < 3; ++s) {
    v.push_back(s * 0.005f);
    v.push_back(s == 2 ? 0.0f : 1.0f);  // frame 2 is a break
    for (float x : {1.5f + s, -2.0f, 3.0f, 0.0f, 1.0f, 0.0f, 10.0f, 20.0f, std::nanf(""), 0.5f}) v.push_back(x);
  }
  std::string data = floatBytes(v);
  for (std::size_t i = 0; i < data.size(); i += 4) std::swap(data[i], data[i + 3]), std::swap(data[i + 1], data[i + 2]);
  writeBytes(dir / "m.ema", h + data);
  PosStreamReader r((dir / "m.ema").string());
  EXPECT_EQ(r.header().channels, 2);
  EXPECT_EQ(r.header().channel_names, (std::vector<std::string>{"T1", "ref"}));
  EXPECT_EQ(r.header().rate_hz, 200);
  std::vector<PosRecord> f(2);
  ASSERT_TRUE(r.next(f.data()));
  EXPECT_EQ(f[0].x_mm, 1.5f);
  EXPECT_NEAR(f[0].phi_deg, 90.0, 1e-5);  // normal (0, 1, 0)
  EXPECT_NEAR(f[0].theta_deg, 0.0, 1e-5);
  EXPECT_TRUE(std::isnan(f[0].rms));
  EXPECT_EQ(f[1].y_mm, 20.0f);
  EXPECT_TRUE(std::isnan(f[1].z_mm));  // NaN in the file: a lost coil
  EXPECT_TRUE(std::isnan(f[1].phi_deg));
  ASSERT_TRUE(r.next(f.data()));
  EXPECT_EQ(f[0].x_mm, 2.5f);
  ASSERT_TRUE(r.next(f.data()));
  EXPECT_TRUE(std::isnan(f[0].x_mm));  // break
  EXPECT_FALSE(r.next(f.data()));
}

TEST(EstTrack, BadInputNamesOffsetOrLine) {
  TempDir dir;
  protocol::PosWriteOptions o;
  writeEst((dir / "g.ema").string(), o, true);
  std::string good = readBytes(dir / "g.ema");
  std::size_t data = good.find("EST_Header_End\n") + 15;
  std::size_t frame = 4 * (2 + 21);
  writeBytes(dir / "trunc.ema", good.substr(0, good.size() - 3));
  expectFormatError([&] { PosStreamReader r((dir / "trunc.ema").string()); },
                    {"at byte " + std::to_string(data + 24 * frame), "25 frames", "24 whole frames"});
  writeBytes(dir / "long.ema", good + "xx");
  expectFormatError([&] { PosStreamReader r((dir / "long.ema").string()); },
                    {"at byte " + std::to_string(data + 25 * frame), "2 more bytes"});
  std::string nf = good;
  nf.replace(nf.find("NumFrames"), 9, "NumFramez");
  writeBytes(dir / "nf.ema", nf);
  expectFormatError([&] { PosStreamReader r((dir / "nf.ema").string()); }, {"NumFrames"});
  writeBytes(dir / "magic.ema", "EST_File Wave\nEST_Header_End\n");
  expectFormatError([&] { PosStreamReader r((dir / "magic.ema").string(), SweepFormat::EstTrack); }, {"line 1", "EST_File Track"});
  writeBytes(dir / "noend.ema", "EST_File Track\nNumFrames 1\n");
  expectFormatError([&] { PosStreamReader r((dir / "noend.ema").string()); }, {"EST_Header_End"});
  writeBytes(dir / "names.ema", "EST_File Track\nDataType ascii\nNumFrames 1\nNumChannels 1\nChannel_0 f0\nEST_Header_End\n0 1 2\n");
  expectFormatError([&] { PosStreamReader r((dir / "names.ema").string()); }, {"_px"});
  std::string ascii =
      "EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 3\nBreaksPresent true\n"
      "Channel_0 A_px\nChannel_1 A_py\nChannel_2 A_pz\nEST_Header_End\n0.000\t1\t1 2 3\n0.005\t1\t1 2\n";
  writeBytes(dir / "fields.ema", ascii);
  expectFormatError(
      [&] {
        PosStreamReader r((dir / "fields.ema").string());
        std::vector<PosRecord> f(1);
        while (r.next(f.data())) {
        }
      },
      {"line 11", "5 fields", "4 fields"});
  std::string extra = ascii;
  extra.replace(extra.rfind("1 2\n"), 4, "1 2 3\n0.010 1 4 5 6\n");
  writeBytes(dir / "extra.ema", extra);
  expectFormatError(
      [&] {
        PosStreamReader r((dir / "extra.ema").string());
        std::vector<PosRecord> f(1);
        while (r.next(f.data())) {
        }
      },
      {"line 12", "end of the file"});
  std::string inf = ascii;
  inf.replace(inf.rfind("1 2\n"), 4, "1 inf 3\n");
  writeBytes(dir / "inf.ema", inf);
  expectFormatError(
      [&] {
        PosStreamReader r((dir / "inf.ema").string());
        std::vector<PosRecord> f(1);
        while (r.next(f.data())) {
        }
      },
      {"line 11", "Inf"});
}

}  // namespace
}  // namespace emalive::test
