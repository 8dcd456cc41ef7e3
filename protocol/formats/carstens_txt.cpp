// Carstens normpos text export: one sample per line, 7 tab-separated columns per channel
// (x y z phi theta rms extra), "%.2f" numbers, "\n" line ends, no header and no rate.
// Reading accepts tabs or spaces, CRLF, NaN ("nan", "NaN"); the first line fixes the column count.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/pos_source.hpp"
#include "protocol/formats/text_lines.hpp"

namespace emalive::protocol::detail {

namespace {

constexpr double kTxtDefaultRateHz = 250.0;  // AG501 normpos output

class TxtPosSource : public PosSource {
 public:
  TxtPosSource(const std::string& path, const PosReadOptions& options) : file_(path), lines_(file_) {
    header_.format = SweepFormat::CarstensTxt;
    header_.transmitters = 0;
    header_.rate_hz = options.rate_hz > 0 ? options.rate_hz : kTxtDefaultRateHz;
    // The first non-empty line fixes the channel count.
    while (lines_.next(line_)) {
      splitFields(line_, fields_);
      if (!fields_.empty()) break;
    }
    if (fields_.empty())
      throw FormatError::inFile(path, "at least one line of 7 numbers per channel", "an empty file");
    if (fields_.size() % kPosValuesPerChannel != 0)
      throw FormatError::atLine(path, lines_.lineNumber(),
                                "a multiple of 7 columns (x y z phi theta rms extra per channel)",
                                std::to_string(fields_.size()) + " columns");
    header_.channels = static_cast<int>(fields_.size() / kPosValuesPerChannel);
    pending_ = true;
  }
  const SweepHeader& header() const override { return header_; }
  bool next(PosRecord* records) override {
    if (!pending_) {
      for (;;) {
        if (!lines_.next(line_)) return false;
        splitFields(line_, fields_);
        if (!fields_.empty()) break;
      }
    }
    pending_ = false;
    const std::size_t want = static_cast<std::size_t>(header_.channels) * kPosValuesPerChannel;
    if (fields_.size() != want)
      throw FormatError::atLine(file_.path(), lines_.lineNumber(),
                                std::to_string(want) + " columns (" + std::to_string(header_.channels) +
                                    " channels x 7, as on the first line)",
                                std::to_string(fields_.size()) + " columns");
    float* v = &records[0].x_mm;
    for (std::size_t i = 0; i < want; ++i)
      if (!parseFloat(fields_[i], v[i]))
        throw FormatError::atLine(file_.path(), lines_.lineNumber(),
                                  "a number in column " + std::to_string(i + 1), quoteForMessage(fields_[i]));
    checkNoInf(file_.path(), records, header_.channels, sample_, true, lines_.lineNumber());
    ++sample_;
    return true;
  }

 private:
  BinaryFileReader file_;
  TextLineReader lines_;
  SweepHeader header_;
  std::string line_;
  std::vector<std::string_view> fields_;
  bool pending_ = false;
  std::uint64_t sample_ = 0;
};

class TxtPosSink : public PosSink {
 public:
  TxtPosSink(const std::string& path, const SweepHeader& header, const PosWriteOptions& options)
      : channels_(header.channels), decimals_(options.txt_decimals), file_(path) {
    if (decimals_ < 0 || decimals_ > 9)
      throw FormatError::inFile(path, "0..9 decimals for text output", std::to_string(decimals_));
  }
  void write(const PosRecord* records) override {
    line_.clear();
    const float* v = &records[0].x_mm;
    char buf[64];
    for (int i = 0; i < channels_ * kPosValuesPerChannel; ++i) {
      if (i) line_ += '\t';
      if (std::isnan(v[i])) {
        line_ += "NaN";
        continue;
      }
      std::snprintf(buf, sizeof buf, "%.*f", decimals_, static_cast<double>(v[i]));
      // Carstens prints values that round to zero without a sign ("0.00", not "-0.00").
      const char* text = buf;
      if (buf[0] == '-' && std::strspn(buf + 1, "0.") == std::strlen(buf + 1)) ++text;
      line_ += text;
    }
    line_ += '\n';
    file_.write(line_.data(), line_.size());
  }
  void flush() override { file_.flush(); }
  void sync() override { file_.sync(); }
  void close() override { file_.close(); }

 private:
  int channels_;
  int decimals_;
  BinaryFileWriter file_;
  std::string line_;
};

}  // namespace

std::unique_ptr<PosSource> openTxtPosSource(const std::string& path, const PosReadOptions& options) {
  return std::make_unique<TxtPosSource>(path, options);
}

std::unique_ptr<PosSink> openTxtPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options) {
  return std::make_unique<TxtPosSink>(path, header, options);
}

}  // namespace emalive::protocol::detail
