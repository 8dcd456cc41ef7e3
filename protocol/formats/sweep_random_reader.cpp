#include "protocol/formats/sweep_random_reader.hpp"

#include "protocol/format_error.hpp"
#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_record.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol {
namespace {

// The AG500's headerless files: 12 channels, a fixed sample size, no rate stored.
void headerlessAg500(const detail::BinaryFileReader& file, SweepFormat format, SweepHeader& h) {
  const bool amp = format == SweepFormat::Ag500Amp;
  h.format = format;
  h.channels = kAg500Channels;
  h.transmitters = amp ? kAg500Transmitters : 0;
  h.rate_hz = kAg500RateHz;
  const std::uint64_t sample = 4ull * kAg500Channels * (amp ? kAg500Transmitters : kPosValuesPerChannel);
  if (file.size() % sample != 0)
    throw FormatError::atOffset(file.path(), file.size() / sample * sample,
                                std::string("whole AG500 ") + (amp ? "amplitude" : "position") + " samples of " +
                                    std::to_string(sample) + " bytes",
                                std::to_string(file.size() % sample) + " trailing bytes (truncated file?)");
  h.samples = file.size() / sample;
}

}  // namespace

SweepRandomReader::SweepRandomReader(const std::string& path, SweepFormat format)
    : file_(std::make_unique<detail::BinaryFileReader>(path)) {
  if (format == SweepFormat::Auto) {
    const SweepFormat by_name = formatForExtension(path);
    format = sniffBinaryFormat(*file_, by_name == SweepFormat::Ag500Pos ? SweepFormat::Ag500Pos : SweepFormat::Ag500Amp);
  }
  switch (format) {
    case SweepFormat::Ag50xAmp:
    case SweepFormat::Ag50xPos: header_ = detail::readAg50xHeader(*file_, format); break;
    case SweepFormat::Ag500Amp:
    case SweepFormat::Ag500Pos: headerlessAg500(*file_, format, header_); break;
    default:
      throw FormatError::inFile(path, "a binary AG500/AG50x sweep (.amp or .pos)",
                                std::string("format ") + formatName(format));
  }
  data_offset_ = file_->offset();
  values_per_sample_ = header_.channels * (isAmplitudes() ? header_.transmitters : kPosValuesPerChannel);
}

void SweepRandomReader::read(std::uint64_t index, float* values) {
  const std::uint64_t bytes = 4ull * static_cast<std::uint64_t>(values_per_sample_);
  const std::uint64_t at = data_offset_ + index * bytes;
  if (file_->offset() != at) file_->seek(at);
  if (index >= samples() || file_->read(values, bytes) != bytes)
    throw FormatError::atOffset(file_->path(), at, "a whole sample of " + std::to_string(bytes) + " bytes",
                                "end of file (truncated while open?)");
  detail::fromLittleEndian(values, static_cast<std::size_t>(values_per_sample_));
}

}  // namespace emalive::protocol
