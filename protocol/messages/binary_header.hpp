#pragma once
// The 48-byte little-endian header that starts every binary stream message (docs/protocol.md,
// "Server → client, binary"), and the little-endian byte helpers the encoders share.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "protocol/messages/frame_messages.hpp"

namespace emalive::protocol {

constexpr std::size_t kBinaryHeaderBytes = 48;
constexpr std::uint8_t kBinaryVersion = 1;
constexpr std::size_t kTimeSentOffset = 40;  // where t_sent lives, patched per client at send

// TemplateMesh: the template tongue (docs/biofeedback.md), the mesh payload, float32 only.
enum class BinaryKind : std::uint8_t { Coils = 1, Mesh = 2, TemplateMesh = 3 };

struct BinaryHeader {
  BinaryKind kind = BinaryKind::Coils;
  std::uint8_t version = kBinaryVersion;
  std::uint16_t flags = 0;
  std::uint32_t payload_bytes = 0;
  FrameTimes times;
};

// Appends a header to out.
void appendBinaryHeader(std::string& out, const BinaryHeader& header);
// Reads the header at the start of message; nullopt if it is shorter than 48 bytes, has an
// unknown kind or version, or its payload length disagrees with the message length.
std::optional<BinaryHeader> readBinaryHeader(std::string_view message);
// Overwrites t_sent in an encoded binary message (no-op if it is too short).
void patchBinaryTimeSent(std::string& message, double t_sent_s);

// Little-endian appenders/readers (the build targets little-endian hosts; memcpy keeps them
// free of alignment and aliasing problems).
template <typename T>
inline void appendLe(std::string& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}
template <typename T>
inline T readLe(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

}  // namespace emalive::protocol
