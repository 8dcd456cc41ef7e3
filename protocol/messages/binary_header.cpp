#include "protocol/messages/binary_header.hpp"

namespace emalive::protocol {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the binary stream is little-endian");

void appendBinaryHeader(std::string& out, const BinaryHeader& header) {
  appendLe<std::uint8_t>(out, static_cast<std::uint8_t>(header.kind));
  appendLe<std::uint8_t>(out, header.version);
  appendLe<std::uint16_t>(out, header.flags);
  appendLe<std::uint32_t>(out, header.payload_bytes);
  appendLe<std::uint64_t>(out, header.times.seq);
  appendLe<double>(out, header.times.t_device_s);
  appendLe<double>(out, header.times.t_received_s);
  appendLe<double>(out, header.times.t_processed_s);
  appendLe<double>(out, header.times.t_sent_s);
}

std::optional<BinaryHeader> readBinaryHeader(std::string_view message) {
  if (message.size() < kBinaryHeaderBytes) return std::nullopt;
  const char* p = message.data();
  BinaryHeader h;
  const auto kind = readLe<std::uint8_t>(p);
  if (kind < 1 || kind > 3) return std::nullopt;
  h.kind = static_cast<BinaryKind>(kind);
  h.version = readLe<std::uint8_t>(p + 1);
  if (h.version != kBinaryVersion) return std::nullopt;
  h.flags = readLe<std::uint16_t>(p + 2);
  h.payload_bytes = readLe<std::uint32_t>(p + 4);
  if (h.payload_bytes != message.size() - kBinaryHeaderBytes) return std::nullopt;
  h.times.seq = readLe<std::uint64_t>(p + 8);
  h.times.t_device_s = readLe<double>(p + 16);
  h.times.t_received_s = readLe<double>(p + 24);
  h.times.t_processed_s = readLe<double>(p + 32);
  h.times.t_sent_s = readLe<double>(p + 40);
  return h;
}

void patchBinaryTimeSent(std::string& message, double t_sent_s) {
  if (message.size() < kBinaryHeaderBytes) return;
  std::memcpy(message.data() + kTimeSentOffset, &t_sent_s, sizeof(double));
}

}  // namespace emalive::protocol
