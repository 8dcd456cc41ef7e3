// Carstens tab-separated .txt: agreement with the real 0021.pos, byte-exact export, bad input.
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

TEST(CarstensTxt, RealTextExportAgreesWithThePosFileToTwoDecimals) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.txt");
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  PosStreamReader txt((sharedDataDir() / "ag501-greek/0021.txt").string());
  PosStreamReader pos((sharedDataDir() / "ag501-greek/0021.pos").string());
  EXPECT_EQ(txt.header().format, SweepFormat::CarstensTxt);
  ASSERT_EQ(txt.header().channels, 16);
  EXPECT_EQ(txt.header().rate_hz, 250);
  std::vector<PosRecord> a(16), b(16);
  std::uint64_t n = 0;
  double worst = 0;
  while (pos.next(b.data())) {
    ASSERT_TRUE(txt.next(a.data())) << "text ends early at sample " << n;
    const float* x = &a[0].x_mm;
    const float* y = &b[0].x_mm;
    for (int i = 0; i < 16 * 7; ++i) {
      // "%.2f" of the float: half a unit in the last place, plus float rounding of the text.
      double d = std::fabs(static_cast<double>(x[i]) - y[i]);
      worst = std::max(worst, d);
      ASSERT_LE(d, 0.005 + 1e-5 * std::fabs(y[i]) + 1e-6) << "sample " << n << " value " << i;
    }
    ++n;
  }
  EXPECT_FALSE(txt.next(a.data()));
  EXPECT_EQ(n, 5021u);
  EXPECT_GT(worst, 0.001);  // the text really is rounded
}

TEST(CarstensTxt, WritingThePosFileReproducesCarstensTextByteForByte) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.txt");
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  TempDir dir;
  PosStreamReader pos((sharedDataDir() / "ag501-greek/0021.pos").string());
  SweepHeader h = pos.header();
  h.format = SweepFormat::CarstensTxt;
  PosStreamWriter w((dir / "0021.txt").string(), h);
  std::vector<PosRecord> f(16);
  while (pos.next(f.data())) w.write(f.data());
  w.close();
  EXPECT_EQ(readBytes(dir / "0021.txt"), readBytes(sharedDataDir() / "ag501-greek/0021.txt"));
}

TEST(CarstensTxt, RoundTripWithNineDecimalsIsExactAndKeepsNaN) {
  TempDir dir;
  SweepHeader h;
  h.format = SweepFormat::CarstensTxt;
  h.channels = 3;
  protocol::PosWriteOptions o;
  o.txt_decimals = 9;
  std::vector<PosRecord> all;
  {
    PosStreamWriter w((dir / "r.txt").string(), h, o);
    for (int s = 0; s < 20; ++s) {
      std::vector<PosRecord> f{syntheticRecord(s, 0), syntheticRecord(s, 1), syntheticRecord(s, 2)};
      if (s == 4) f[1] = PosRecord{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
      w.write(f.data());
      all.insert(all.end(), f.begin(), f.end());
    }
    w.close();
  }
  protocol::PosReadOptions ro;
  ro.rate_hz = 100;
  PosStreamReader r((dir / "r.txt").string(), SweepFormat::Auto, ro);
  EXPECT_EQ(r.header().rate_hz, 100);
  EXPECT_EQ(r.header().channels, 3);
  std::vector<PosRecord> f(3);
  for (int s = 0; s < 20; ++s) {
    ASSERT_TRUE(r.next(f.data()));
    for (int c = 0; c < 3; ++c) {
      const float* x = &f[c].x_mm;
      const float* y = &all[3 * s + c].x_mm;
      for (int k = 0; k < 7; ++k) {
        if (std::isnan(y[k])) EXPECT_TRUE(std::isnan(x[k]));
        else EXPECT_NEAR(x[k], y[k], 1e-9 + 1e-7 * std::fabs(y[k]));
      }
    }
  }
  EXPECT_FALSE(r.next(f.data()));
}

void readAll(const std::string& path) {
  PosStreamReader r(path, SweepFormat::CarstensTxt);
  std::vector<PosRecord> f(r.header().channels);
  while (r.next(f.data())) {
  }
}

TEST(CarstensTxt, BadInputNamesLineAndColumn) {
  TempDir dir;
  std::string row = "1.00\t2.00\t3.00\t4.00\t5.00\t6.00\t0.00";
  writeBytes(dir / "cols.txt", row + "\n" + row + "\t1.0\n");
  expectFormatError([&] { readAll((dir / "cols.txt").string()); }, {"cols.txt line 2", "7 columns", "8 columns"});
  writeBytes(dir / "garbage.txt", row + "\n" + row + "\n1.00\t2.00\tabc\t4.00\t5.00\t6.00\t0.00\n");
  expectFormatError([&] { readAll((dir / "garbage.txt").string()); }, {"line 3", "column 3", "'abc'"});
  writeBytes(dir / "six.txt", "1 2 3 4 5 6\n");
  expectFormatError([&] { readAll((dir / "six.txt").string()); }, {"line 1", "multiple of 7", "6 columns"});
  writeBytes(dir / "inf.txt", row + "\n1\t2\t3\tinf\t5\t6\t0\n");
  expectFormatError([&] { readAll((dir / "inf.txt").string()); }, {"line 2", "phi", "Inf"});
  writeBytes(dir / "empty.txt", "\n\n");
  expectFormatError([&] { readAll((dir / "empty.txt").string()); }, {"empty file"});
  writeBytes(dir / "hex.txt", "0x10 2 3 4 5 6 7\n");
  expectFormatError([&] { readAll((dir / "hex.txt").string()); }, {"line 1", "column 1"});
}

TEST(CarstensTxt, AcceptsSpacesCrlfAndBlankLines) {
  TempDir dir;
  writeBytes(dir / "w.txt", "1 2 3 4 5 6 7\r\n\r\n  8\t9 10 11 12 13 NaN\r\n");
  PosStreamReader r((dir / "w.txt").string());
  std::vector<PosRecord> f(1);
  ASSERT_TRUE(r.next(f.data()));
  EXPECT_EQ(f[0].extra, 7);
  ASSERT_TRUE(r.next(f.data()));
  EXPECT_EQ(f[0].x_mm, 8);
  EXPECT_TRUE(std::isnan(f[0].extra));
  EXPECT_FALSE(r.next(f.data()));
}

}  // namespace
}  // namespace emalive::test
