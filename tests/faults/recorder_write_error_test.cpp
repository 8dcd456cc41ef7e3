// The recorder when the disk fills up mid-recording, made deterministic with a file size limit
// (RLIMIT_FSIZE, SIGXFSZ ignored: write() then fails with EFBIG just like ENOSPC). The .amp must
// keep every whole sample that made it, cut off the partial one, stop, and report an error that
// names the file; the sidecar agrees with the file. Its own binary: the limit is per process.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "protocol/formats/amp_stream.hpp"
#include "server/pipeline/recorder.hpp"
#include "tests/drivers/driver_test_support.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit r{bytes, old_.rlim_max};
    ok_ = setrlimit(RLIMIT_FSIZE, &r) == 0;
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
  bool ok_ = false;
};

TEST(RecorderWriteError, KeepsTheWholeSamplesWrittenAndNamesTheFile) {
  test::TempDir dir;
  RecorderOptions o;
  o.dir = dir / "rec";
  o.source = "test";
  o.sync_interval = std::chrono::milliseconds(20);
  Recorder rec(o);
  // 100 samples and a half fit: the write that crosses the limit is partial.
  const rlim_t limit = 100 * 288 + 144;
  std::vector<protocol::Frame> sent;
  {
    FileSizeLimit fsize(limit);
    ASSERT_TRUE(fsize.ok());
    rec.start();
    for (std::uint64_t s = 0; s < 600; ++s) {
      if (s >= 40 && s < 43) continue;  // a gap inside what fits
      if (s >= 300 && s < 302) continue;  // a gap after the failure: not in the sidecar
      sent.push_back(test::makeFrame(s));
      rec.onFrame(sent.back());
    }
    rec.stop();
  }
  const std::string err = rec.error();
  EXPECT_NE(err.find(rec.dataPath().string()), std::string::npos) << err;
  EXPECT_NE(err.find(std::strerror(EFBIG)), std::string::npos) << err;

  std::vector<char> bytes = test::readBytes(rec.dataPath());
  ASSERT_EQ(bytes.size(), 100u * 288u);  // every whole sample that fitted, no partial one
  for (std::size_t i = 0; i < 100; ++i)
    ASSERT_EQ(std::memcmp(bytes.data() + 288 * i, sent[i].amp.data(), 288), 0) << "sample " << i;
  EXPECT_EQ(rec.stats().frames_written, 100u);

  nlohmann::json side = nlohmann::json::parse(std::ifstream(rec.sidecarPath()));
  EXPECT_EQ(side["frames"], 100);
  EXPECT_EQ(side["error"], err);
  ASSERT_EQ(side["gaps"].size(), 1u) << side["gaps"].dump();
  EXPECT_EQ(side["gaps"][0]["sample"], 40);

  // The readers take it as a normal sweep.
  protocol::AmpReadOptions ro;
  ro.allow_non_finite = true;
  protocol::AmpStreamReader amp(rec.dataPath().string(), protocol::SweepFormat::Auto, ro);
  std::vector<float> values(100 * 72 + 72);
  EXPECT_EQ(amp.read(values.data(), 101), 100u);
}

}  // namespace
}  // namespace emalive::server
