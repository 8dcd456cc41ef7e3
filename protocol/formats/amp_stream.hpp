#pragma once
// Streaming access to amplitude sweeps: AG500 .amp (no header, 12 channels x 6 transmitters,
// float32 LE) and AG50x .amp (ASCII header with Calf_Channel_ lines, 9 transmitters).
// Frame-by-frame, constant memory, block-buffered I/O. Values of one frame are channel-major as in
// the file: value (channel c, transmitter t) at index c * transmitters + t.
#include <cstdint>
#include <memory>
#include <string>

#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

struct AmpReadOptions {
  // NaN/Inf amplitudes are a FormatError by default (naming byte offset, sample, channel and
  // transmitter). Set for recordings with dead channels: the values are passed through.
  bool allow_non_finite = false;
  // Rate to report for headerless AG500 files (they do not store it); 0 = 200 Hz.
  double rate_hz = 0;
};

class AmpStreamReader {
 public:
  // Auto tells AG500 from AG50x by the magic. Throws FormatError on bad headers or sizes that are
  // not whole frames (before any sample is read).
  explicit AmpStreamReader(const std::string& path, SweepFormat format = SweepFormat::Auto,
                           AmpReadOptions options = {});
  const SweepHeader& header() const { return header_; }
  // Reads the next frame into values[channels * transmitters]; false at the end.
  bool next(float* values);
  // Reads up to max_frames frames at once (the fast path); returns how many.
  std::size_t read(float* values, std::size_t max_frames);
  std::uint64_t samplesRead() const { return samples_read_; }

 private:
  void check(const float* values, std::size_t frames) const;
  std::unique_ptr<detail::BinaryFileReader> file_;
  SweepHeader header_;
  AmpReadOptions options_;
  std::uint64_t data_offset_ = 0;
  std::size_t frame_values_ = 0;
  std::uint64_t samples_read_ = 0;
};

class AmpStreamWriter {
 public:
  // header.format: Ag500Amp (needs 12 x 6), Ag50xAmp (needs 9 transmitters), or Auto (AG500 when
  // 12 x 6, else AG50x). Throws FormatError if the file cannot be created.
  AmpStreamWriter(const std::string& path, const SweepHeader& header);
  ~AmpStreamWriter();
  void write(const float* values);  // one whole frame
  void flush();                     // to the OS
  void sync();                      // flush + fsync
  void close();
  std::uint64_t samplesWritten() const { return samples_written_; }
  const SweepHeader& header() const { return header_; }

 private:
  std::unique_ptr<detail::BinaryFileWriter> file_;
  SweepHeader header_;
  std::size_t frame_values_ = 0;
  std::uint64_t samples_written_ = 0;
};

}  // namespace emalive::protocol
