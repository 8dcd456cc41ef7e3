#pragma once
// Shared body of the format fuzzers: the input bytes go to a per-process temporary file (the
// readers take paths), the reader reads every frame, and only FormatError is an expected outcome;
// anything else (crash, other exception, sanitizer report) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/pos_stream.hpp"

namespace emalive::fuzz {

// A per-process temporary file, removed at exit. In /dev/shm (RAM) when there is one: on disk the
// writes, not the readers, would bound the executions per second.
class TempInput {
 public:
  explicit TempInput(const char* ext)
      : path_(std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") + "/emalive-fuzz-" +
              std::to_string(::getpid()) + ext) {}
  ~TempInput() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline bool writeInput(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return true;
}

// Caps the frames read so a fuzzer input that announces huge sizes cannot take long.
constexpr int kMaxFrames = 4096;

inline void readPos(const std::string& path, protocol::SweepFormat format) {
  try {
    protocol::PosStreamReader r(path, format);
    std::vector<protocol::PosRecord> f(r.header().channels);
    for (int i = 0; i < kMaxFrames && r.next(f.data()); ++i) {
    }
  } catch (const protocol::FormatError&) {
  }
}

inline void readAmp(const std::string& path, protocol::SweepFormat format, bool allow_nan) {
  try {
    protocol::AmpReadOptions o;
    o.allow_non_finite = allow_nan;
    protocol::AmpStreamReader r(path, format, o);
    std::vector<float> f(static_cast<std::size_t>(r.header().channels) * r.header().transmitters);
    for (int i = 0; i < kMaxFrames && r.next(f.data()); ++i) {
    }
  } catch (const protocol::FormatError&) {
  }
}

}  // namespace emalive::fuzz
