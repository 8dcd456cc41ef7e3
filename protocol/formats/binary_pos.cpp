// AG500 .pos (no header, 12 channels x 7 float32 LE) and AG50x .pos (ASCII header, then
// channels x 7 float32 LE per sample).
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_source.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol::detail {

namespace {

constexpr double kAg500PosRateHz = 200.0;

class BinaryPosSource : public PosSource {
 public:
  BinaryPosSource(const std::string& path, SweepFormat format, const PosReadOptions& options)
      : file_(path) {
    format = sniffBinaryFormat(file_, format);
    if (format == SweepFormat::Ag50xPos || format == SweepFormat::Ag50xAmp) {
      header_ = readAg50xHeader(file_, SweepFormat::Ag50xPos);
      if (options.rate_hz > 0) header_.rate_hz = options.rate_hz;
    } else {
      header_.format = SweepFormat::Ag500Pos;
      header_.channels = kAg500Channels;
      header_.transmitters = 0;
      header_.rate_hz = options.rate_hz > 0 ? options.rate_hz : kAg500PosRateHz;
      const std::uint64_t frame = 4ull * kAg500Channels * kPosValuesPerChannel;
      if (file_.size() % frame != 0)
        throw FormatError::atOffset(path, file_.size() / frame * frame,
                                    "whole AG500 position frames of 336 bytes (12 x 7 float32)",
                                    std::to_string(file_.size() % frame) + " trailing bytes (truncated file?)");
      header_.samples = file_.size() / frame;
    }
    frame_bytes_ = sizeof(PosRecord) * header_.channels;
  }
  const SweepHeader& header() const override { return header_; }
  bool next(PosRecord* records) override {
    std::uint64_t at = file_.offset();
    std::size_t got = file_.read(records, frame_bytes_);
    if (got == 0) return false;
    if (got != frame_bytes_)
      throw FormatError::atOffset(file_.path(), at, "a whole frame of " + std::to_string(frame_bytes_) + " bytes",
                                  std::to_string(got) + " bytes (file shrank?)");
    fromLittleEndian(&records[0].x_mm, kPosValuesPerChannel * header_.channels);
    checkNoInf(file_.path(), records, header_.channels, sample_, false, at);
    ++sample_;
    return true;
  }

 private:
  BinaryFileReader file_;
  SweepHeader header_;
  std::size_t frame_bytes_ = 0;
  std::uint64_t sample_ = 0;
};

class BinaryPosSink : public PosSink {
 public:
  BinaryPosSink(const std::string& path, const SweepHeader& header) : header_(header) {
    if (header_.format == SweepFormat::Ag500Pos && header_.channels != kAg500Channels)
      throw FormatError::inFile(path, "12 channels for an AG500 .pos (pick them with --channels)",
                                std::to_string(header_.channels));
    if (header_.channels < 1) throw FormatError::inFile(path, "at least one channel", "0");
    file_ = std::make_unique<BinaryFileWriter>(path);
    if (header_.format == SweepFormat::Ag50xPos) {
      std::string bytes = ag50xHeaderBytes(header_, SweepFormat::Ag50xPos);
      file_->write(bytes.data(), bytes.size());
    }
  }
  void write(const PosRecord* records) override {
    std::size_t n = sizeof(PosRecord) * header_.channels;
    if (kHostLittleEndian) {
      file_->write(records, n);
    } else {
      std::vector<PosRecord> tmp(records, records + header_.channels);
      byteSwap32(tmp.data(), n / 4);
      file_->write(tmp.data(), n);
    }
  }
  void flush() override { file_->flush(); }
  void sync() override { file_->sync(); }
  void close() override { file_->close(); }

 private:
  SweepHeader header_;
  std::unique_ptr<BinaryFileWriter> file_;
};

}  // namespace

std::unique_ptr<PosSource> openBinaryPosSource(const std::string& path, SweepFormat format,
                                               const PosReadOptions& options) {
  return std::make_unique<BinaryPosSource>(path, format, options);
}

std::unique_ptr<PosSink> openBinaryPosSink(const std::string& path, const SweepHeader& header) {
  return std::make_unique<BinaryPosSink>(path, header);
}

}  // namespace emalive::protocol::detail
