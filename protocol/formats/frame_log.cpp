#include "protocol/formats/frame_log.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "protocol/format_error.hpp"

namespace emalive::protocol {
namespace {

constexpr char kMagic[8] = {'E', 'M', 'A', 'F', 'R', 'L', 'O', 'G'};
constexpr std::uint32_t kVersion = 1;

template <typename T>
void put(std::vector<std::uint8_t>& out, T v) {
  static_assert(sizeof(T) <= 8, "scalar");
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

template <typename T>
T get(const std::uint8_t* p) {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  T v;
  std::memcpy(&v, &bits, sizeof(T));
  return v;
}

}  // namespace

std::vector<std::uint8_t> frameLogHeader(int sensors) {
  std::vector<std::uint8_t> h(kMagic, kMagic + 8);
  put<std::uint32_t>(h, kVersion);
  put<std::uint32_t>(h, static_cast<std::uint32_t>(sensors));
  put<std::uint32_t>(h, static_cast<std::uint32_t>(frameLogRecordBytes(sensors)));
  h.resize(kFrameLogHeaderBytes, 0);
  return h;
}

void appendFrameLogRecord(const Frame& f, int sensors, std::vector<std::uint8_t>& out) {
  put<std::uint64_t>(out, f.seq);
  put<double>(out, f.t_device_s);
  put<std::int64_t>(out, f.t_received_ns);
  put<std::uint64_t>(out, f.device.timestamp_us);
  put<std::uint32_t>(out, f.device.counter);
  put<std::uint32_t>(out, f.device.sweep_number);
  put<std::uint32_t>(out, f.valid_mask);
  out.push_back(static_cast<std::uint8_t>((f.device.sweep_recording ? 1 : 0) | (f.kind == FrameKind::Poses ? 2 : 0)));
  out.push_back(f.transmitters);
  out.push_back(0);
  out.push_back(0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < sensors; ++c) {
    const DevicePose& p = f.poses[static_cast<std::size_t>(c)];
    for (int k = 0; k < 4; ++k) put<float>(out, p.has_rotation ? p.q_wxyz[static_cast<std::size_t>(k)] : nan);
  }
}

FrameLogReader::FrameLogReader(const std::string& path) : file_(std::make_unique<detail::BinaryFileReader>(path)) {
  std::uint8_t h[kFrameLogHeaderBytes];
  if (file_->read(h, sizeof h) != sizeof h || std::memcmp(h, kMagic, 8) != 0)
    throw FormatError::atOffset(path, 0, "an emalive frame log (magic EMAFRLOG)", "other bytes");
  if (get<std::uint32_t>(h + 8) != kVersion)
    throw FormatError::atOffset(path, 8, "frame log version 1", std::to_string(get<std::uint32_t>(h + 8)));
  const std::uint32_t n = get<std::uint32_t>(h + 12);
  if (n == 0 || n > static_cast<std::uint32_t>(kMaxSensors))
    throw FormatError::atOffset(path, 12, "1 to 24 sensors", std::to_string(n));
  sensors_ = static_cast<int>(n);
  const std::uint32_t rb = get<std::uint32_t>(h + 16);
  if (rb != frameLogRecordBytes(sensors_))
    throw FormatError::atOffset(path, 16, "record size " + std::to_string(frameLogRecordBytes(sensors_)), std::to_string(rb));
  const std::uint64_t data = file_->size() - kFrameLogHeaderBytes;
  if (data % rb != 0)
    throw FormatError::atOffset(path, kFrameLogHeaderBytes + data / rb * rb, "whole records of " + std::to_string(rb) + " bytes",
                                std::to_string(data % rb) + " trailing bytes");
  records_ = data / rb;
  buf_.resize(rb);
}

void FrameLogReader::read(std::uint64_t index, FrameLogRecord& rec, Frame& frame) {
  const std::uint64_t at = kFrameLogHeaderBytes + index * buf_.size();
  if (file_->offset() != at) file_->seek(at);
  if (index >= records_ || file_->read(buf_.data(), buf_.size()) != buf_.size())
    throw FormatError::atOffset(file_->path(), at, "a whole record", "end of file");
  const std::uint8_t* p = buf_.data();
  rec.seq = get<std::uint64_t>(p);
  rec.t_device_s = get<double>(p + 8);
  rec.t_received_ns = get<std::int64_t>(p + 16);
  rec.device.timestamp_us = get<std::uint64_t>(p + 24);
  rec.device.counter = get<std::uint32_t>(p + 32);
  rec.device.sweep_number = get<std::uint32_t>(p + 36);
  rec.valid_mask = get<std::uint32_t>(p + 40);
  rec.device.sweep_recording = (p[44] & 1) != 0;
  rec.pose_frame = (p[44] & 2) != 0;
  rec.transmitters = p[45];
  for (int c = 0; c < sensors_; ++c) {
    const std::uint8_t* q = p + 48 + 16 * c;
    DevicePose& pose = frame.poses[static_cast<std::size_t>(c)];
    pose.has_rotation = !std::isnan(get<float>(q));
    if (pose.has_rotation)
      for (int k = 0; k < 4; ++k) pose.q_wxyz[static_cast<std::size_t>(k)] = get<float>(q + 4 * k);
  }
}

}  // namespace emalive::protocol
