#pragma once
// The frame log beside a recording (NNNN.frames): per recorded sample, what the sweep files of
// the field cannot hold, so that a replay gives the same stream again:
//   sequence number, device and host timestamps, the device's raw counter, sweep-recording bit,
//   sweep number and microsecond timestamp, the valid mask, and each sensor's full rotation
//   (NDI Wave quaternions).
// Little-endian binary, fixed-size records after a 32-byte header (docs/formats.md):
//   header: "EMAFRLOG" | u32 version (1) | u32 sensors N | u32 record bytes (48 + 16 N) | 12 zero bytes
//   record: u64 seq | f64 t_device_s | i64 t_received_ns | u64 timestamp_us | u32 counter |
//           u32 sweep_number | u32 valid_mask | u8 flags (bit 0 sweep recording, bit 1 pose frame) |
//           u8 transmitters | 2 zero bytes | N x (f32 w, x, y, z), NaN where a sensor has no rotation
// Record i belongs to sample i of the sweep files of the same recording.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "protocol/formats/binary_file.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol {

constexpr std::size_t kFrameLogHeaderBytes = 32;
constexpr std::size_t frameLogRecordBytes(int sensors) { return 48 + 16 * static_cast<std::size_t>(sensors); }

// The 32 header bytes of a log for `sensors` sensors.
std::vector<std::uint8_t> frameLogHeader(int sensors);
// Appends the record of `frame` (its first `sensors` sensors) to out.
void appendFrameLogRecord(const Frame& frame, int sensors, std::vector<std::uint8_t>& out);

// What a record holds, applied to a frame: seq, times, device stamp, valid mask, rotations.
struct FrameLogRecord {
  std::uint64_t seq = 0;
  double t_device_s = 0;
  std::int64_t t_received_ns = 0;
  DeviceStamp device;
  std::uint32_t valid_mask = 0;
  bool pose_frame = false;
  int transmitters = 0;
};

class FrameLogReader {
 public:
  // Throws FormatError (cannot open, bad magic/version/record size, not whole records).
  explicit FrameLogReader(const std::string& path);
  int sensors() const { return sensors_; }
  std::uint64_t records() const { return records_; }
  // Reads record `index` into rec and, for each sensor with a rotation, frame.poses[c].q_wxyz /
  // has_rotation. Throws FormatError naming the offset when the file is short.
  void read(std::uint64_t index, FrameLogRecord& rec, Frame& frame);

 private:
  std::unique_ptr<detail::BinaryFileReader> file_;
  int sensors_ = 0;
  std::uint64_t records_ = 0;
  std::vector<std::uint8_t> buf_;
};

}  // namespace emalive::protocol
