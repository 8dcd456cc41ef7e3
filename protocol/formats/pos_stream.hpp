#pragma once
// Streaming access to every position-like format: AG500 .pos, AG50x .pos (V001-V003 read, V003
// written), Carstens tab-separated .txt, EST_Track (binary either byte order, or ASCII) and BVH
// (EMA convention, read back into positions and axes). Frame by frame, constant memory.
// One frame = header().channels PosRecords. NaN = missing sample (preserved); Inf = FormatError.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "protocol/formats/pos_record.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

namespace detail {
class PosSource;
class PosSink;
}  // namespace detail

struct PosReadOptions {
  // Rate for files that do not store one (AG500 .pos: 200 Hz, Carstens .txt: 250 Hz by default);
  // when set it also overrides EST/BVH/AG50x rates. 0 = the file's or the default.
  double rate_hz = 0;
};

struct PosWriteOptions {
  bool est_ascii = false;       // EST_Track: DataType ascii instead of binary
  bool est_big_endian = false;  // EST_Track binary: ByteOrder 10
  bool bvh_single_root = false; // BVH: one channel-less ROOT, coils as JOINTs (three.js)
  int txt_decimals = 2;         // Carstens .txt: digits after the point (Carstens writes 2)
  std::array<float, 3> bvh_end_site{0.0f, 0.0f, -1.0f};  // BVH End Site = rest coil axis
};

class PosStreamReader {
 public:
  // Auto: by magic, then extension. Throws FormatError on a bad header (before any sample).
  explicit PosStreamReader(const std::string& path, SweepFormat format = SweepFormat::Auto,
                           PosReadOptions options = {});
  ~PosStreamReader();
  PosStreamReader(PosStreamReader&&) noexcept;
  PosStreamReader& operator=(PosStreamReader&&) noexcept;
  const SweepHeader& header() const;
  bool next(PosRecord* records);  // header().channels records; false at the end
  std::uint64_t samplesRead() const { return samples_read_; }

 private:
  std::unique_ptr<detail::PosSource> source_;
  std::uint64_t samples_read_ = 0;
};

class PosStreamWriter {
 public:
  // header.format picks the writer (Ag500Pos needs 12 channels). Throws FormatError when the
  // file cannot be created.
  PosStreamWriter(const std::string& path, const SweepHeader& header, PosWriteOptions options = {});
  ~PosStreamWriter();  // closes (errors swallowed; call close() to see them)
  PosStreamWriter(PosStreamWriter&&) noexcept;
  PosStreamWriter& operator=(PosStreamWriter&&) noexcept;
  void write(const PosRecord* records);  // one whole frame
  void flush();
  void sync();
  void close();  // patches frame counts in EST/BVH headers
  std::uint64_t samplesWritten() const { return samples_written_; }

 private:
  std::unique_ptr<detail::PosSink> sink_;
  std::uint64_t samples_written_ = 0;
};

}  // namespace emalive::protocol
