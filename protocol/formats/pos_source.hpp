#pragma once
// Internal interfaces behind PosStreamReader / PosStreamWriter, one implementation per format.
#include <memory>
#include <string>

#include "protocol/formats/pos_stream.hpp"

namespace emalive::protocol::detail {

class PosSource {
 public:
  virtual ~PosSource() = default;
  virtual const SweepHeader& header() const = 0;
  virtual bool next(PosRecord* records) = 0;
};

class PosSink {
 public:
  virtual ~PosSink() = default;
  virtual void write(const PosRecord* records) = 0;
  virtual void flush() = 0;
  virtual void sync() = 0;
  virtual void close() = 0;
};

std::unique_ptr<PosSource> openBinaryPosSource(const std::string& path, SweepFormat format,
                                               const PosReadOptions& options);
std::unique_ptr<PosSource> openTxtPosSource(const std::string& path, const PosReadOptions& options);
std::unique_ptr<PosSource> openEstPosSource(const std::string& path, const PosReadOptions& options);
std::unique_ptr<PosSource> openBvhPosSource(const std::string& path, const PosReadOptions& options);

std::unique_ptr<PosSink> openBinaryPosSink(const std::string& path, const SweepHeader& header);
std::unique_ptr<PosSink> openTxtPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options);
std::unique_ptr<PosSink> openEstPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options);
std::unique_ptr<PosSink> openBvhPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options);

// Throws FormatError (at `where`, a byte offset or a line) if a record holds +-Inf.
void checkNoInf(const std::string& path, const PosRecord* records, int channels,
                std::uint64_t sample, bool is_line, std::uint64_t where);

}  // namespace emalive::protocol::detail
