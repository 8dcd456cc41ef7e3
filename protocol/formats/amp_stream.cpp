#include "protocol/formats/amp_stream.hpp"

#include <cmath>
#include <cstring>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol {

AmpStreamReader::AmpStreamReader(const std::string& path, SweepFormat format, AmpReadOptions options)
    : file_(std::make_unique<detail::BinaryFileReader>(path)), options_(options) {
  if (format == SweepFormat::Auto) format = sniffBinaryFormat(*file_, SweepFormat::Ag500Amp);
  if (format == SweepFormat::Ag50xAmp) {
    header_ = detail::readAg50xHeader(*file_, SweepFormat::Ag50xAmp);
  } else if (format == SweepFormat::Ag500Amp) {
    header_.format = SweepFormat::Ag500Amp;
    header_.channels = kAg500Channels;
    header_.transmitters = kAg500Transmitters;
    header_.rate_hz = options.rate_hz > 0 ? options.rate_hz : kAg500RateHz;
    const std::uint64_t frame = 4ull * kAg500ValuesPerFrame;
    if (file_->size() % frame != 0)
      throw FormatError::atOffset(path, file_->size() / frame * frame,
                                  "whole AG500 amplitude frames of 288 bytes (12 x 6 float32)",
                                  std::to_string(file_->size() % frame) + " trailing bytes (truncated file?)");
    header_.samples = file_->size() / frame;
  } else {
    throw FormatError::inFile(path, "an amplitude file (ag500-amp or ag50x-amp)",
                              std::string("format ") + formatName(format));
  }
  data_offset_ = file_->offset();
  frame_values_ = static_cast<std::size_t>(header_.channels) * header_.transmitters;
}

void AmpStreamReader::check(const float* values, std::size_t frames) const {
  if (options_.allow_non_finite) return;
  // Fast pass: a float is NaN or Inf exactly when all its exponent bits are set. This loop has
  // no early exit so the compiler vectorises it; the slow pass below only runs to name the value.
  const std::size_t n = frames * frame_values_;
  std::uint32_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, values + i, 4);
    bad |= static_cast<std::uint32_t>((bits & 0x7F800000u) == 0x7F800000u);
  }
  if (!bad) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(values[i])) continue;
    std::uint64_t sample = samples_read_ + i / frame_values_;
    std::size_t in_frame = i % frame_values_;
    int channel = static_cast<int>(in_frame / header_.transmitters);
    int transmitter = static_cast<int>(in_frame % header_.transmitters);
    std::uint64_t offset = data_offset_ + 4 * (sample * frame_values_ + in_frame);
    throw FormatError::atOffset(
        file_->path(), offset,
        "a finite amplitude (sample " + std::to_string(sample) + ", channel " +
            std::to_string(channel + 1) + ", transmitter " + std::to_string(transmitter + 1) +
            "; AmpReadOptions::allow_non_finite / --allow-nan accepts them)",
        std::isnan(values[i]) ? "NaN" : "Inf");
  }
}

std::size_t AmpStreamReader::read(float* values, std::size_t max_frames) {
  const std::size_t frame_bytes = 4 * frame_values_;
  std::size_t got = file_->read(values, max_frames * frame_bytes);
  std::size_t frames = got / frame_bytes;
  if (got % frame_bytes != 0)  // the file shrank since we opened it
    throw FormatError::atOffset(file_->path(), file_->offset() - got % frame_bytes,
                                "a whole frame of " + std::to_string(frame_bytes) + " bytes",
                                std::to_string(got % frame_bytes) + " bytes");
  detail::fromLittleEndian(values, frames * frame_values_);
  check(values, frames);
  samples_read_ += frames;
  return frames;
}

bool AmpStreamReader::next(float* values) { return read(values, 1) == 1; }

AmpStreamWriter::AmpStreamWriter(const std::string& path, const SweepHeader& header) : header_(header) {
  if (header_.format == SweepFormat::Auto)
    header_.format = header_.channels == kAg500Channels && header_.transmitters == kAg500Transmitters
                         ? SweepFormat::Ag500Amp
                         : SweepFormat::Ag50xAmp;
  if (header_.format == SweepFormat::Ag500Amp) {
    if (header_.channels != kAg500Channels || header_.transmitters != kAg500Transmitters)
      throw FormatError::inFile(path, "12 channels x 6 transmitters for an AG500 .amp",
                                std::to_string(header_.channels) + " x " + std::to_string(header_.transmitters));
  } else if (header_.format == SweepFormat::Ag50xAmp) {
    if (header_.transmitters != detail::kAg50xTransmitters || header_.channels < 1)
      throw FormatError::inFile(path, "9 transmitters for an AG50x .amp",
                                std::to_string(header_.transmitters));
  } else {
    throw FormatError::inFile(path, "an amplitude format to write", formatName(header_.format));
  }
  file_ = std::make_unique<detail::BinaryFileWriter>(path);
  if (header_.format == SweepFormat::Ag50xAmp) {
    std::string bytes = detail::ag50xHeaderBytes(header_, SweepFormat::Ag50xAmp);
    file_->write(bytes.data(), bytes.size());
  }
  frame_values_ = static_cast<std::size_t>(header_.channels) * header_.transmitters;
}

AmpStreamWriter::~AmpStreamWriter() = default;

void AmpStreamWriter::write(const float* values) {
  if (detail::kHostLittleEndian) {
    file_->write(values, 4 * frame_values_);
  } else {
    std::vector<float> tmp(values, values + frame_values_);
    detail::byteSwap32(tmp.data(), tmp.size());
    file_->write(tmp.data(), 4 * frame_values_);
  }
  ++samples_written_;
}

void AmpStreamWriter::flush() { file_->flush(); }
void AmpStreamWriter::sync() { file_->sync(); }
void AmpStreamWriter::close() { file_->close(); }

}  // namespace emalive::protocol
