#pragma once
// Random-access reader of one amplitude sweep for replay: AG500 .amp (headerless, 72 float32 LE
// per sample) or AG50x .amp (ASCII header, 9 float32 per channel per sample). Random access is
// what replay's seek needs.
//
// AG50x to AmpFrame (which is AG500-shaped, 12 channels x 6 transmitters): channels 1..12 of the
// file map to channels 1..12 of the frame, and transmitters 1..6 of each to transmitters 1..6;
// transmitters 7..9 are dropped, and channels the file lacks are NaN and marked invalid. AG501
// transmitter geometry differs from the AG500's, so such frames exercise the link, pipeline and
// recorder, not the AG500 solver.
//
// In both formats a channel whose six values are not all finite is marked invalid.
#include <cstdint>
#include <cstdio>
#include <string>

#include "protocol/frame.hpp"

namespace emalive::drivers {

class SweepFile {
 public:
  // Opens and checks the file. Throws protocol::FormatError (cannot open, AG50x .pos instead of
  // .amp, bad header, size not whole samples).
  explicit SweepFile(const std::string& path);
  ~SweepFile();
  SweepFile(const SweepFile&) = delete;
  SweepFile& operator=(const SweepFile&) = delete;

  bool isAg50x() const { return ag50x_; }
  int fileChannels() const { return channels_; }
  int fileTransmitters() const { return transmitters_; }
  double rateHz() const { return rate_hz_; }  // from the AG50x header; 0 for AG500 files
  std::uint64_t samples() const { return samples_; }

  // Reads sample index (< samples()) into frame.amp and frame.valid_mask. Throws FormatError
  // if the read fails (file truncated since opening).
  void read(std::uint64_t index, protocol::AmpFrame& frame);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  bool ag50x_ = false;
  int channels_ = protocol::kAg500Channels;
  int transmitters_ = protocol::kAg500Transmitters;
  double rate_hz_ = 0.0;
  std::uint64_t header_bytes_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t next_index_ = 0;  // file position, in samples
};

}  // namespace emalive::drivers
