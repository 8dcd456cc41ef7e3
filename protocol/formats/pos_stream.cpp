#include "protocol/formats/pos_stream.hpp"

#include <cmath>

#include "protocol/format_error.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_source.hpp"

namespace emalive::protocol {

namespace detail {

void checkNoInf(const std::string& path, const PosRecord* records, int channels,
                std::uint64_t sample, bool is_line, std::uint64_t where) {
  static const char* kFields[] = {"x", "y", "z", "phi", "theta", "rms", "extra"};
  for (int c = 0; c < channels; ++c) {
    const float* v = &records[c].x_mm;
    for (int k = 0; k < kPosValuesPerChannel; ++k) {
      if (!std::isinf(v[k])) continue;
      std::string expected = "a finite value or NaN (sample " + std::to_string(sample) + ", channel " +
                             std::to_string(c + 1) + ", " + kFields[k] + ")";
      std::string found = v[k] > 0 ? "Inf" : "-Inf";
      if (is_line) throw FormatError::atLine(path, where, expected, found);
      throw FormatError::atOffset(path, where + 4 * (7 * c + k), expected, found);
    }
  }
}

}  // namespace detail

PosStreamReader::PosStreamReader(const std::string& path, SweepFormat format, PosReadOptions options) {
  if (format == SweepFormat::Auto) format = detectFormat(path);
  switch (format) {
    case SweepFormat::Ag500Pos:
    case SweepFormat::Ag50xPos:
      source_ = detail::openBinaryPosSource(path, format, options);
      break;
    case SweepFormat::CarstensTxt: source_ = detail::openTxtPosSource(path, options); break;
    case SweepFormat::EstTrack: source_ = detail::openEstPosSource(path, options); break;
    case SweepFormat::Bvh: source_ = detail::openBvhPosSource(path, options); break;
    case SweepFormat::Auto:
      throw FormatError::inFile(path, "a known position format (magic or extension .pos .txt .ema .est .bvh)",
                                "neither");
    default:
      throw FormatError::inFile(path, "a position file", std::string("format ") + formatName(format));
  }
}

PosStreamReader::~PosStreamReader() = default;
PosStreamReader::PosStreamReader(PosStreamReader&&) noexcept = default;
PosStreamReader& PosStreamReader::operator=(PosStreamReader&&) noexcept = default;

const SweepHeader& PosStreamReader::header() const { return source_->header(); }

bool PosStreamReader::next(PosRecord* records) {
  if (!source_->next(records)) return false;
  ++samples_read_;
  return true;
}

PosStreamWriter::PosStreamWriter(const std::string& path, const SweepHeader& header, PosWriteOptions options) {
  SweepHeader h = header;
  if (h.format == SweepFormat::Auto) h.format = formatForExtension(path);
  switch (h.format) {
    case SweepFormat::Ag500Pos:
    case SweepFormat::Ag50xPos: sink_ = detail::openBinaryPosSink(path, h); break;
    case SweepFormat::CarstensTxt: sink_ = detail::openTxtPosSink(path, h, options); break;
    case SweepFormat::EstTrack: sink_ = detail::openEstPosSink(path, h, options); break;
    case SweepFormat::Bvh: sink_ = detail::openBvhPosSink(path, h, options); break;
    default:
      throw FormatError::inFile(path, "a position format to write", formatName(h.format));
  }
}

PosStreamWriter::~PosStreamWriter() {
  try {
    if (sink_) sink_->close();
  } catch (...) {
  }
}
PosStreamWriter::PosStreamWriter(PosStreamWriter&&) noexcept = default;
PosStreamWriter& PosStreamWriter::operator=(PosStreamWriter&&) noexcept = default;

void PosStreamWriter::write(const PosRecord* records) {
  sink_->write(records);
  ++samples_written_;
}
void PosStreamWriter::flush() { sink_->flush(); }
void PosStreamWriter::sync() { sink_->sync(); }
void PosStreamWriter::close() { sink_->close(); }

}  // namespace emalive::protocol
