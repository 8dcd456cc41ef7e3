#pragma once
// Random access to the binary sweeps of the field, whose samples all have one size: AG500 .amp
// (headerless, 12 x 6 float32), AG50x .amp (ASCII header, N x 9), AG500 .pos (headerless,
// 12 x 7) and AG50x .pos (ASCII header, N x 7). Replay's seek needs it; the streaming readers
// (AmpStreamReader, PosStreamReader) are for whole-file conversions. One header parser serves
// both (ag50x_header.hpp).
#include <cstdint>
#include <memory>
#include <string>

#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

class SweepRandomReader {
 public:
  // format Auto: the AG50x magic, else the extension (.amp, .pos). Throws FormatError (cannot
  // open, not one of the four formats, bad header, data not whole samples).
  explicit SweepRandomReader(const std::string& path, SweepFormat format = SweepFormat::Auto);

  const SweepHeader& header() const { return header_; }
  bool isAmplitudes() const { return isAmplitudeFormat(header_.format); }
  std::uint64_t samples() const { return *header_.samples; }
  // float32 values per sample: channels x transmitters (amp) or channels x 7 (pos).
  int valuesPerSample() const { return values_per_sample_; }
  // Reads sample `index` (< samples()) into values[valuesPerSample()], host order, as stored
  // (NaN kept). Throws FormatError naming the offset if the file was truncated since opening.
  void read(std::uint64_t index, float* values);
  const std::string& path() const { return file_->path(); }

 private:
  std::unique_ptr<detail::BinaryFileReader> file_;
  SweepHeader header_;
  std::uint64_t data_offset_ = 0;
  int values_per_sample_ = 0;
};

}  // namespace emalive::protocol
