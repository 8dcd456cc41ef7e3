#include "protocol/device/cs5_snapshot.hpp"

#include <cmath>
#include <cstring>

#include "protocol/format_error.hpp"

namespace emalive::protocol {
namespace {

std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

float getF32(const std::uint8_t* p) {
  const std::uint32_t bits = getU32(p);
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

void putU32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}

void putF32(std::uint8_t* p, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  putU32(p, bits);
}

void getRecords(const std::uint8_t* p, int n, std::array<PosRecord, kMaxSensors>& out) {
  for (int c = 0; c < n; ++c) {
    float v[kPosValuesPerChannel];
    for (int k = 0; k < kPosValuesPerChannel; ++k) v[k] = getF32(p + 4 * (kPosValuesPerChannel * c + k));
    out[static_cast<std::size_t>(c)] = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
}

void putRecords(std::uint8_t* p, int n, const std::array<PosRecord, kMaxSensors>& in) {
  for (int c = 0; c < n; ++c) {
    const PosRecord& r = in[static_cast<std::size_t>(c)];
    const float v[kPosValuesPerChannel] = {r.x_mm, r.y_mm, r.z_mm, r.phi_deg, r.theta_deg, r.rms, r.extra};
    for (int k = 0; k < kPosValuesPerChannel; ++k) putF32(p + 4 * (kPosValuesPerChannel * c + k), v[k]);
  }
}

}  // namespace

float Cs5Snapshot::taxDist() const {
  float v;
  std::memcpy(&v, &extra[0], 4);
  return v;
}

void Cs5Snapshot::setTaxDist(float v) { std::memcpy(&extra[0], &v, 4); }

Cs5Snapshot decodeCs5Snapshot(const std::uint8_t* data, std::size_t size) {
  Cs5Snapshot s;
  decodeCs5Snapshot(data, size, cs5LayoutFromSize(size), s);
  return s;
}

void decodeCs5Snapshot(const std::uint8_t* data, std::size_t size, Cs5Layout layout, Cs5Snapshot& out) {
  const Cs5LayoutInfo& l = cs5LayoutInfo(layout);
  if (size != l.reply_bytes)
    throw FormatError::atOffset("cs5 data reply", size,
                                "exactly " + std::to_string(l.reply_bytes) + " bytes (" + cs5LayoutDescription(layout) + ")",
                                std::to_string(size) + " bytes");
  const int n = l.sensors, t = l.transmitters, nt = n * t;
  out = Cs5Snapshot();
  out.layout = layout;
  const std::uint32_t word = getU32(data + kCs5CounterOffset);
  out.counter = word & kCs5CounterMask;
  out.sweep_recording = (word & kCs5RecordingBit) != 0;
  out.sweep_number = getU32(data + kCs5SweepOffset);
  for (int i = 0; i < nt; ++i) {
    out.data_s[static_cast<std::size_t>(i)] = getF32(data + kCs5DataSOffset + 4 * std::size_t(i));
    out.data_c[static_cast<std::size_t>(i)] = getF32(data + cs5DataCOffset(n, t) + 4 * std::size_t(i));
  }
  for (std::size_t k = 0; k < kCs5ExtraWords; ++k) out.extra[k] = getU32(data + cs5ExtraOffset(n, t) + 4 * k);
  getRecords(data + cs5PosOffset(n, t), n, out.pos);
  if (l.head_block) getRecords(data + cs5HeadOffset(n, t), n, out.head);
}

void encodeCs5Snapshot(const Cs5Snapshot& s, std::uint8_t* out) {
  const Cs5LayoutInfo& l = s.info();
  const int n = l.sensors, t = l.transmitters, nt = n * t;
  putU32(out + kCs5CounterOffset, s.counterWord());
  putU32(out + kCs5SweepOffset, s.sweep_number);
  for (int i = 0; i < nt; ++i) {
    putF32(out + kCs5DataSOffset + 4 * std::size_t(i), s.data_s[static_cast<std::size_t>(i)]);
    putF32(out + cs5DataCOffset(n, t) + 4 * std::size_t(i), s.data_c[static_cast<std::size_t>(i)]);
  }
  for (std::size_t k = 0; k < kCs5ExtraWords; ++k) putU32(out + cs5ExtraOffset(n, t) + 4 * k, s.extra[k]);
  putRecords(out + cs5PosOffset(n, t), n, s.pos);
  if (l.head_block) putRecords(out + cs5HeadOffset(n, t), n, s.head);
}

std::vector<std::uint8_t> encodeCs5Snapshot(const Cs5Snapshot& s) {
  std::vector<std::uint8_t> out(s.info().reply_bytes);
  encodeCs5Snapshot(s, out.data());
  return out;
}

bool isEmptyCs5Reply(const std::uint8_t* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i)
    if (data[i] != 0) return false;
  return true;
}

void cs5SnapshotToFrame(const Cs5Snapshot& s, Cs5Ag500Frames ag500, Frame& out) {
  const Cs5LayoutInfo& l = s.info();
  const int n = l.sensors, t = l.transmitters;
  const bool amplitudes = s.layout == Cs5Layout::Ag500 && ag500 == Cs5Ag500Frames::Amplitudes;
  const std::uint64_t seq = out.seq;
  const double t_device_s = out.t_device_s;
  const std::int64_t t_received_ns = out.t_received_ns;
  out = Frame::posesFrame(n);
  out.seq = seq;
  out.t_device_s = t_device_s;
  out.t_received_ns = t_received_ns;
  out.kind = amplitudes ? FrameKind::Amplitudes : FrameKind::Poses;
  out.transmitters = static_cast<std::uint8_t>(t);
  std::uint32_t mask = 0;
  for (int c = 0; c < n; ++c) {
    bool finite = true;
    for (int k = 0; k < t; ++k) {
      const float v = s.data_s[static_cast<std::size_t>(t * c + k)];
      out.at(c, k) = v;
      finite = finite && std::isfinite(v);
    }
    const PosRecord& r = s.pos[static_cast<std::size_t>(c)];
    out.poses[static_cast<std::size_t>(c)].record = r;
    const bool pos_ok = std::isfinite(r.x_mm) && std::isfinite(r.y_mm) && std::isfinite(r.z_mm) &&
                        (!l.head_block || ((s.posOk() >> c) & 1u));
    if (amplitudes ? finite : pos_ok) mask |= 1u << c;
  }
  out.valid_mask = mask;
  out.has_head_poses = l.head_block;
  if (l.head_block)
    for (int c = 0; c < n; ++c) out.head_poses[static_cast<std::size_t>(c)] = s.head[static_cast<std::size_t>(c)];
  out.device.counter = s.counter;
  out.device.sweep_recording = s.sweep_recording;
  out.device.sweep_number = s.sweep_number;
  out.device.timestamp_us = 0;
}

}  // namespace emalive::protocol
