#include "protocol/messages/coils_encoder.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "protocol/messages/binary_header.hpp"

namespace emalive::protocol {
namespace {

constexpr int kTimeSentWidth = 20;  // "%20.6f": any non-negative time below 1e13 s
constexpr std::size_t kCoilRecordBytes = 32;

void appendVec3(std::string& out, const std::array<float, 3>& v) {
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) out += ',';
    appendJsonNumber(out, v[i]);
  }
  out += ']';
}

void appendFixedTime(char* dst, double t_s) {
  char buf[64];
  if (!(t_s >= 0.0 && t_s < 1e13)) t_s = 0.0;  // keeps the width; such clocks do not occur
  std::snprintf(buf, sizeof buf, "%*.6f", kTimeSentWidth, t_s);
  std::memcpy(dst, buf, kTimeSentWidth);
}

}  // namespace

const char* toString(CoilStatus status) {
  switch (status) {
    case CoilStatus::Ok: return "ok";
    case CoilStatus::Recovered: return "recovered";
    case CoilStatus::Failed: return "failed";
    case CoilStatus::Missing: return "missing";
  }
  return "missing";
}

void appendJsonNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void appendJsonNumber(std::string& out, float value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void appendJsonString(std::string& out, std::string_view text) {
  out += '"';
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
}

CoilsJson encodeCoilsJson(const CoilFrame& frame, const std::vector<std::string>& names) {
  CoilsJson msg;
  std::string& out = msg.text;
  out.reserve(160 + 96 * frame.sensors.size());
  out += "{\"type\":\"coils\",\"seq\":";
  out += std::to_string(frame.times.seq);
  out += ",\"t_device\":";
  appendJsonNumber(out, frame.times.t_device_s);
  out += ",\"t_received\":";
  appendJsonNumber(out, frame.times.t_received_s);
  out += ",\"t_processed\":";
  appendJsonNumber(out, frame.times.t_processed_s);
  out += ",\"t_sent\":";
  msg.t_sent_offset = out.size();
  out.append(kTimeSentWidth, ' ');
  appendFixedTime(out.data() + msg.t_sent_offset, frame.times.t_sent_s);
  out += ",\"sensors\":[";
  for (std::size_t i = 0; i < frame.sensors.size(); ++i) {
    const CoilPose& s = frame.sensors[i];
    if (i) out += ',';
    out += "{\"name\":";
    appendJsonString(out, i < names.size() ? names[i] : "S" + std::to_string(i + 1));
    if (hasPose(s.status)) {
      out += ",\"pos\":";
      appendVec3(out, s.pos_mm);
      out += ",\"axis\":";
      appendVec3(out, s.axis);
    } else {
      out += ",\"pos\":null,\"axis\":null";
    }
    out += ",\"rms\":";
    appendJsonNumber(out, s.rms);
    out += ",\"status\":\"";
    out += toString(s.status);
    out += "\"}";
  }
  out += "]}";
  return msg;
}

void patchCoilsJsonTimeSent(CoilsJson& message, double t_sent_s) {
  if (message.t_sent_offset + kTimeSentWidth > message.text.size()) return;
  appendFixedTime(message.text.data() + message.t_sent_offset, t_sent_s);
}

std::string encodeCoilsBinary(const CoilFrame& frame) {
  const auto n = static_cast<std::uint16_t>(frame.sensors.size());
  BinaryHeader h;
  h.kind = BinaryKind::Coils;
  h.payload_bytes = static_cast<std::uint32_t>(4 + kCoilRecordBytes * n);
  h.times = frame.times;
  std::string out;
  out.reserve(kBinaryHeaderBytes + h.payload_bytes);
  appendBinaryHeader(out, h);
  appendLe<std::uint16_t>(out, n);
  appendLe<std::uint16_t>(out, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint16_t i = 0; i < n; ++i) {
    const CoilPose& s = frame.sensors[i];
    const bool pose = hasPose(s.status);
    for (float v : s.pos_mm) appendLe<float>(out, pose ? v : nan);
    for (float v : s.axis) appendLe<float>(out, pose ? v : nan);
    appendLe<float>(out, s.rms);
    appendLe<std::uint8_t>(out, static_cast<std::uint8_t>(s.status));
    out.append(3, '\0');
  }
  return out;
}

std::optional<CoilFrame> decodeCoilsBinary(std::string_view message) {
  auto h = readBinaryHeader(message);
  if (!h || h->kind != BinaryKind::Coils || h->payload_bytes < 4) return std::nullopt;
  const char* p = message.data() + kBinaryHeaderBytes;
  const auto n = readLe<std::uint16_t>(p);
  if (h->payload_bytes != 4 + kCoilRecordBytes * n) return std::nullopt;
  CoilFrame f;
  f.times = h->times;
  f.sensors.resize(n);
  p += 4;
  for (std::uint16_t i = 0; i < n; ++i, p += kCoilRecordBytes) {
    CoilPose& s = f.sensors[i];
    for (int k = 0; k < 3; ++k) s.pos_mm[k] = readLe<float>(p + 4 * k);
    for (int k = 0; k < 3; ++k) s.axis[k] = readLe<float>(p + 12 + 4 * k);
    s.rms = readLe<float>(p + 24);
    const auto status = readLe<std::uint8_t>(p + 28);
    if (status > 3) return std::nullopt;
    s.status = static_cast<CoilStatus>(status);
  }
  return f;
}

}  // namespace emalive::protocol
