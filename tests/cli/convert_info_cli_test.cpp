// `emalive convert` and `emalive info` as a user runs them: the built binary, exit codes
// (0 ok, 1 data error, 2 usage error), output lines, and the files it writes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "protocol/formats/pos_stream.hpp"
#include "tests/protocol/formats_test_util.hpp"
#include "tests/test_support.hpp"

namespace emalive::test {
namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::string shared(const char* rel) { return (sharedDataDir() / rel).string(); }

TEST(CliInfo, DescribesTheRealAg501SweepInTheContractOrder) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  TempDir dir;
  CliResult r = runEmalive(dir, {"info", shared("ag501-greek/0021.pos")});
  ASSERT_EQ(r.code, 0) << r.err;
  auto l = lines(r.out);
  ASSERT_GE(l.size(), 8u);
  EXPECT_EQ(l[0], "format: ag50x-pos");
  EXPECT_EQ(l[1], "channels: 16");
  EXPECT_EQ(l[2], "rate_hz: 250");
  EXPECT_EQ(l[3], "samples: 5021");
  EXPECT_EQ(l[4], "duration_s: 20.084");
  EXPECT_EQ(l[5], "NumberOfChannels: 16");
  EXPECT_EQ(l[6], "SamplingFrequencyHz: 250");
  EXPECT_NE(r.out.find("\nrecorded: 2016-11-21T17:54:58.502\n"), std::string::npos);
}

TEST(CliInfo, JsonHasTheSameFields) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  TempDir dir;
  CliResult r = runEmalive(dir, {"info", "--json", shared("ag500-tapadm-demo/0001.amp")});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "ag500-amp");
  EXPECT_EQ(j["channels"], 12);
  EXPECT_EQ(j["transmitters"], 6);
  EXPECT_EQ(j["rate_hz"], 200.0);
  EXPECT_EQ(j["samples"], 250);
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 1.25);
  EXPECT_TRUE(j["header"].is_object());
}

TEST(CliInfo, CountsTextSamplesAndTakesARate) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.txt");
  TempDir dir;
  CliResult r = runEmalive(dir, {"info", "--rate", "100", shared("ag501-greek/0021.txt")});
  ASSERT_EQ(r.code, 0) << r.err;
  auto l = lines(r.out);
  ASSERT_GE(l.size(), 5u);
  EXPECT_EQ(l[0], "format: txt");
  EXPECT_EQ(l[1], "channels: 16");
  EXPECT_EQ(l[2], "rate_hz: 100");
  EXPECT_EQ(l[3], "samples: 5021");
  EXPECT_EQ(l[4], "duration_s: 50.21");
}

TEST(CliConvert, CopiesRealFilesByteForByte) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.txt");
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.pos");
  TempDir dir;
  struct Case {
    const char* in;
    const char* out;
    const char* expect;
  };
  for (Case c : {Case{"ag501-greek/0021.pos", "a.pos", "ag501-greek/0021.pos"},
                 Case{"ag501-greek/0021.pos", "a.txt", "ag501-greek/0021.txt"},
                 Case{"ag500-tapadm-demo/0001.amp", "b.amp", "ag500-tapadm-demo/0001.amp"},
                 Case{"ag500-tapadm-demo/0001.pos", "b.pos", "ag500-tapadm-demo/0001.pos"}}) {
    CliResult r = runEmalive(dir, {"convert", shared(c.in), (dir / c.out).string()});
    ASSERT_EQ(r.code, 0) << c.in << ": " << r.err;
    EXPECT_EQ(readBytes(dir / c.out), readBytes(shared(c.expect))) << c.in << " -> " << c.out;
  }
}

TEST(CliConvert, ChainsThroughEveryPositionFormatWithChannelsAndNames) {
  EMALIVE_REQUIRE_SHARED_FILE("ag501-greek/0021.pos");
  TempDir dir;
  std::string names = "HL,HR,TB,TD,TT,UL,LL,X8";
  ASSERT_EQ(runEmalive(dir, {"convert", shared("ag501-greek/0021.pos"), (dir / "a.ema").string(), "--channels", "1-8",
                      "--names", names}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"convert", (dir / "a.ema").string(), (dir / "b.est").string(), "--to", "est-ascii"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"convert", (dir / "b.est").string(), (dir / "c.ema").string(), "--to", "est-be"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"convert", (dir / "c.ema").string(), (dir / "d.bvh").string(), "--to", "bvh-single"}).code, 0);
  ASSERT_EQ(runEmalive(dir, {"convert", (dir / "d.bvh").string(), (dir / "e.bvh").string()}).code, 0);
  CliResult r = runEmalive(dir, {"convert", (dir / "e.bvh").string(), (dir / "f.pos").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  CliResult info = runEmalive(dir, {"info", (dir / "e.bvh").string()});
  ASSERT_EQ(info.code, 0);
  EXPECT_NE(info.out.find("channel_names: HL,HR,TB,TD,TT,UL,LL,X8\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("rate_hz: 250\n"), std::string::npos);
  // The chain kept positions exactly and axes to float precision.
  protocol::PosStreamReader a(shared("ag501-greek/0021.pos"));
  protocol::PosStreamReader f((dir / "f.pos").string());
  EXPECT_EQ(f.header().format, protocol::SweepFormat::Ag50xPos);
  ASSERT_EQ(f.header().channels, 8);
  EXPECT_EQ(f.header().rate_hz, 250);
  std::vector<protocol::PosRecord> ra(16), rf(8);
  std::uint64_t n = 0;
  while (a.next(ra.data())) {
    ASSERT_TRUE(f.next(rf.data()));
    for (int c = 0; c < 8; ++c) {
      ASSERT_EQ(rf[c].x_mm, ra[c].x_mm);
      ASSERT_EQ(rf[c].y_mm, ra[c].y_mm);
      auto u = axisOf(ra[c].phi_deg, ra[c].theta_deg), v = axisOf(rf[c].phi_deg, rf[c].theta_deg);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(u[k], v[k], 2e-6);
    }
    ++n;
  }
  EXPECT_EQ(n, 5021u);
  EXPECT_FALSE(f.next(rf.data()));
}

// Amplitudes to positions goes through the solver: the same result as `emalive solve`.
TEST(CliConvert, AmplitudesToPositionsSolvesLikeTheSolveCommand) {
  EMALIVE_REQUIRE_SHARED_FILE("ag500-tapadm-demo/0001.amp");
  TempDir dir;
  CliResult r = runEmalive(dir, {"convert", shared("ag500-tapadm-demo/0001.amp"), (dir / "x.pos").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = runEmalive(dir, {"solve", shared("ag500-tapadm-demo/0001.amp"), (dir / "s.pos").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string converted = readBytes(dir / "x.pos");
  EXPECT_EQ(converted.size(), 250u * 84 * 4);
  EXPECT_TRUE(converted == readBytes(dir / "s.pos"));
}

TEST(CliConvert, BadDataExitsOneNamingTheOffsetAndLeavesNoOutput) {
  TempDir dir;
  writeBytes(dir / "t.amp", std::string(288 * 2 + 7, '\0'));
  CliResult r = runEmalive(dir, {"convert", (dir / "t.amp").string(), (dir / "o.amp").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("at byte 576"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.amp"));
  writeBytes(dir / "g.txt", "1 2 3 4 5 6 7\n1 2 3 4 5 6 x\n");
  r = runEmalive(dir, {"convert", (dir / "g.txt").string(), (dir / "o.pos").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("g.txt line 2"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.pos"));  // removed after the failure
  r = runEmalive(dir, {"info", (dir / "t.amp").string()});
  EXPECT_EQ(r.code, 1);
}

TEST(CliConvert, UsageErrorsExitTwo) {
  TempDir dir;
  writeBytes(dir / "p.txt", "1 2 3 4 5 6 7\n");
  auto p = (dir / "p.txt").string();
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.pos").string(), "--to", "mp4"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.xyz").string()}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.pos").string(), "--channels", "0-3"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.pos").string(), "--names", "A,B"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.pos").string(), "--to", "ag500-pos"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, (dir / "o.amp").string()}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", p, p}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"info"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"info", p, "--from", "wav"}).code, 2);
  EXPECT_EQ(runEmalive(dir, {"convert", "--help"}).code, 0);
  EXPECT_EQ(runEmalive(dir, {"info", "--help"}).code, 0);
  // The one that works: 1 channel text to AG50x pos.
  CliResult ok = runEmalive(dir, {"convert", p, (dir / "o.pos").string(), "--rate", "200"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  CliResult info = runEmalive(dir, {"info", (dir / "o.pos").string()});
  EXPECT_NE(info.out.find("format: ag50x-pos\nchannels: 1\nrate_hz: 200\nsamples: 1\n"), std::string::npos) << info.out;
}

}  // namespace
}  // namespace emalive::test
