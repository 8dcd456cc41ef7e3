// AmpStreamReader / AmpStreamWriter: AG500 and AG50x .amp, real and generated files, bad input.
#include <gtest/gtest.h>

#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/amp_stream.hpp"
#include "tests/protocol/formats_test_util.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

using protocol::AmpStreamReader;
using protocol::AmpStreamWriter;
using protocol::SweepFormat;
using protocol::SweepHeader;

std::vector<float> syntheticAmps(int samples, int values) {
  std::vector<float> v(static_cast<std::size_t>(samples) * values);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(std::sin(0.013 * i) * 1.3);
  return v;
}

SweepHeader ag50xAmpHeader(int channels) {
  SweepHeader h;
  h.format = SweepFormat::Ag50xAmp;
  h.channels = channels;
  h.transmitters = 9;
  h.rate_hz = 250;
  h.keys = {{"NumberOfChannels", std::to_string(channels)}, {"SamplingFrequencyHz", "250"},
            {"recorded", "2016-11-21T17:54:58.502"}};
  for (int c = 0; c < channels; ++c) {
    h.calibration.push_back({});
    for (int t = 0; t < 9; ++t) h.calibration.back().push_back(1.0f + 0.01f * c + 0.001f * t);
  }
  return h;
}

TEST(AmpStream, ReadsTheRealAg500AmpAsLaidOutInTheSpec) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  auto path = (sharedDataDir() / "ag500-tapadm-demo/0001.amp").string();
  std::string bytes = readBytes(path);
  AmpStreamReader r(path);
  EXPECT_EQ(r.header().format, SweepFormat::Ag500Amp);
  EXPECT_EQ(r.header().channels, 12);
  EXPECT_EQ(r.header().transmitters, 6);
  ASSERT_TRUE(r.header().samples.has_value());
  EXPECT_EQ(*r.header().samples, 250u);
  std::vector<float> frame(72);
  int s = 0;
  while (r.next(frame.data())) {
    // value (s, c, t) at byte 4 (72 s + 6 c + t)
    for (int c : {0, 5, 11})
      for (int t : {0, 3, 5}) {
        float expect;
        std::memcpy(&expect, bytes.data() + 4 * (72 * s + 6 * c + t), 4);
        ASSERT_EQ(frame[6 * c + t], expect) << "sample " << s;
      }
    ++s;
  }
  EXPECT_EQ(s, 250);
  EXPECT_EQ(r.samplesRead(), 250u);
}

TEST(AmpStream, RewritesTheRealAg500AmpByteForByte) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  auto path = (sharedDataDir() / "ag500-tapadm-demo/0001.amp").string();
  TempDir dir;
  AmpStreamReader r(path);
  AmpStreamWriter w((dir / "copy.amp").string(), r.header());
  std::vector<float> frame(72);
  while (r.next(frame.data())) w.write(frame.data());
  w.close();
  EXPECT_EQ(w.samplesWritten(), 250u);
  EXPECT_EQ(readBytes(dir / "copy.amp"), readBytes(path));
}

TEST(AmpStream, BlockReadsGiveTheSameFramesAsNext) {
  TempDir dir;
  auto v = syntheticAmps(1000, 72);
  writeBytes(dir / "s.amp", floatBytes(v));
  AmpStreamReader r((dir / "s.amp").string());
  std::vector<float> block(72 * 300);
  std::vector<float> all;
  std::size_t n;
  while ((n = r.read(block.data(), 300)) > 0) all.insert(all.end(), block.begin(), block.begin() + 72 * n);
  EXPECT_EQ(all, v);
  EXPECT_EQ(r.samplesRead(), 1000u);
}

TEST(AmpStream, Ag50xAmpRoundTripKeepsKeysCalibrationAndBytes) {
  TempDir dir;
  SweepHeader h = ag50xAmpHeader(3);
  auto v = syntheticAmps(40, 27);
  {
    AmpStreamWriter w((dir / "a.amp").string(), h);
    for (int s = 0; s < 40; ++s) w.write(v.data() + 27 * s);
    w.close();
  }
  AmpStreamReader r((dir / "a.amp").string());
  const SweepHeader& rh = r.header();
  EXPECT_EQ(rh.format, SweepFormat::Ag50xAmp);
  EXPECT_EQ(rh.channels, 3);
  EXPECT_EQ(rh.transmitters, 9);
  EXPECT_EQ(rh.rate_hz, 250);
  EXPECT_EQ(rh.version, 3);
  ASSERT_EQ(rh.calibration.size(), 3u);
  EXPECT_EQ(rh.calibration, h.calibration);
  ASSERT_GE(rh.keys.size(), 6u);
  EXPECT_EQ(rh.keys[2].first, "recorded");
  EXPECT_EQ(rh.keys[3].first, "Calf_Channel_0");
  std::vector<float> frame(27), got;
  while (r.next(frame.data())) got.insert(got.end(), frame.begin(), frame.end());
  EXPECT_EQ(got, v);
  // Reading and writing back with the read header gives the same bytes.
  AmpStreamReader r2((dir / "a.amp").string());
  AmpStreamWriter w2((dir / "b.amp").string(), r2.header());
  while (r2.next(frame.data())) w2.write(frame.data());
  w2.close();
  EXPECT_EQ(readBytes(dir / "b.amp"), readBytes(dir / "a.amp"));
}

TEST(AmpStream, RejectsATruncatedAg500AmpNamingTheOffset) {
  TempDir dir;
  writeBytes(dir / "t.amp", floatBytes(syntheticAmps(2, 72)) + "abc");
  expectFormatError([&] { AmpStreamReader r((dir / "t.amp").string()); },
                    {"t.amp", "at byte 576", "288 bytes", "3 trailing bytes"});
}

TEST(AmpStream, RejectsNaNNamingOffsetSampleChannelAndTransmitter) {
  TempDir dir;
  auto v = syntheticAmps(3, 72);
  v[72 * 2 + 6 * 4 + 3] = std::nanf("");  // sample 2, channel 5, transmitter 4 (1-based)
  writeBytes(dir / "n.amp", floatBytes(v));
  expectFormatError(
      [&] {
        AmpStreamReader r((dir / "n.amp").string());
        std::vector<float> f(72);
        while (r.next(f.data())) {
        }
      },
      {"at byte " + std::to_string(4 * (72 * 2 + 6 * 4 + 3)), "sample 2", "channel 5", "transmitter 4", "NaN"});
  v[72 * 2 + 6 * 4 + 3] = INFINITY;
  writeBytes(dir / "n.amp", floatBytes(v));
  expectFormatError(
      [&] {
        AmpStreamReader r((dir / "n.amp").string());
        std::vector<float> f(72 * 3);
        r.read(f.data(), 3);
      },
      {"Inf", "transmitter 4"});
  protocol::AmpReadOptions allow;
  allow.allow_non_finite = true;
  AmpStreamReader ok((dir / "n.amp").string(), SweepFormat::Auto, allow);
  std::vector<float> f(72 * 3);
  EXPECT_EQ(ok.read(f.data(), 3), 3u);
  EXPECT_TRUE(std::isinf(f[72 * 2 + 6 * 4 + 3]));
}

std::string ag50xAmpBytes(int channels, int samples) {
  SweepHeader h = ag50xAmpHeader(channels);
  return protocol::detail::ag50xHeaderBytes(h, SweepFormat::Ag50xAmp) + floatBytes(syntheticAmps(samples, 9 * channels));
}

TEST(AmpStream, RejectsAg50xHeadersThatLie) {
  TempDir dir;
  std::string good = ag50xAmpBytes(2, 3);
  // Header size larger than the file.
  std::string lie = good;
  lie.replace(15, 8, "99999999");
  writeBytes(dir / "lie.amp", lie);
  expectFormatError([&] { AmpStreamReader r((dir / "lie.amp").string()); }, {"at byte 15", "header size"});
  // Header size not digits.
  std::string bad = good;
  bad.replace(15, 8, "00x00400");
  writeBytes(dir / "bad.amp", bad);
  expectFormatError([&] { AmpStreamReader r((dir / "bad.amp").string(), SweepFormat::Ag50xAmp); },
                    {"at byte 15", "8 decimal digits"});
  // Wrong version digit.
  std::string magic = good;
  magic[13] = '7';
  writeBytes(dir / "magic.amp", magic);
  expectFormatError([&] { AmpStreamReader r((dir / "magic.amp").string(), SweepFormat::Ag50xAmp); },
                    {"at byte 0", "AG50xDATA_V001"});
  // Data not whole frames.
  writeBytes(dir / "short.amp", good.substr(0, good.size() - 5));
  std::size_t header = good.size() - 4 * 18 * 3;
  expectFormatError([&] { AmpStreamReader r((dir / "short.amp").string()); },
                    {"at byte " + std::to_string(header + 2 * 72), "whole frames of 72 bytes", "67 trailing bytes"});
}

TEST(AmpStream, RejectsChannelCountMismatchBetweenHeaderAndCalfLines) {
  TempDir dir;
  std::string bytes = ag50xAmpBytes(2, 1);
  std::size_t at = bytes.find("NumberOfChannels=2");
  bytes[at + 17] = '3';
  // 3 channels x 9 x 4 = 108-byte frames; 72 data bytes are no whole frame, but the Calf count
  // is checked first.
  writeBytes(dir / "m.amp", bytes);
  expectFormatError([&] { AmpStreamReader r((dir / "m.amp").string()); }, {"3 Calf_Channel_ lines", "found 2"});
}

TEST(AmpStream, RefusesAPositionFileAndWrongWriterShapes) {
  TempDir dir;
  SweepHeader h = ag50xAmpHeader(2);
  h.format = SweepFormat::Ag50xPos;
  writeBytes(dir / "p.pos", protocol::detail::ag50xHeaderBytes(h, SweepFormat::Ag50xPos));
  expectFormatError([&] { AmpStreamReader r((dir / "p.pos").string()); }, {"amplitude file"});
  SweepHeader bad;
  bad.format = SweepFormat::Ag500Amp;
  bad.channels = 16;
  expectFormatError([&] { AmpStreamWriter w((dir / "x.amp").string(), bad); }, {"12 channels x 6 transmitters"});
}

TEST(AmpStream, MissingFileIsAFormatErrorNamingIt) {
  expectFormatError([] { AmpStreamReader r("/nonexistent/dir/x.amp"); }, {"/nonexistent/dir/x.amp", "readable"});
}

}  // namespace
}  // namespace emalive::test
