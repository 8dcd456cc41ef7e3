#pragma once
// The payload of an RTC3D data-frame packet (type 3), in the byte order the client chose with
// SetByteOrder (big-endian by default):
//   u32 component count, then per component a 20-byte header — u32 size (the component's bytes,
//   header included), u32 type, u32 frame number, u64 timestamp (microseconds since the start)
//   — then u32 item count and the items:
//     1 3D marker  16 bytes: f32 x, y, z (mm), reliability (999.0 = not available)
//     2 analog      4 bytes: f32 value
//     3 force      24 bytes: f32 fx, fy, fz, mx, my, mz
//     4 6D tool    32 bytes: f32 q0, qx, qy, qz, x, y, z (mm), rms error
//     5 event      24 bytes: u32 id, u64 time (us), u32 param1..3
// A missing item has every byte 0xFF (NDI's SetMissing). Layout from NDI's sample client
// (rtC3Dframe.h, packed structs) and ematoblender's rtc3d_parser.py.
//
// Decoding is strict about sizes: each known component's size must be exactly 24 + count x item
// size, components must fill the payload exactly, and any disagreement is a FormatError naming
// the offset (from the start of the packet, its 8-byte header included), what was expected and
// what was found. Components of an unknown type are kept as raw bytes, so that decode followed
// by encode gives back the same bytes for every payload that decodes.
// Pure code: no I/O.
#include <cstdint>
#include <vector>

#include "protocol/device/rtc3d_bytes.hpp"
#include "protocol/device/rtc3d_packet.hpp"

namespace emalive::protocol::rtc3d {

enum class ComponentType : std::uint32_t {
  Marker3d = 1,
  Analog = 2,
  Force = 3,
  Tool6d = 4,
  Event = 5,
};

constexpr std::size_t kComponentHeaderSize = 20;  // size, type, frame number, timestamp
constexpr std::size_t kTool6dSize = 32;
constexpr std::size_t kMarker3dSize = 16;
constexpr std::size_t kAnalogSize = 4;
constexpr std::size_t kForceSize = 24;
constexpr std::size_t kEventSize = 24;
constexpr float kReliabilityNotAvailable = 999.0f;

// Item size of a known component type; 0 for unknown types.
std::size_t itemSize(std::uint32_t component_type);

struct Tool6d {
  float q0, qx, qy, qz;      // rotation tool -> device, (w, x, y, z)
  float x_mm, y_mm, z_mm;
  float rms_error;
  // Every byte 0xFF: the device has no pose for this tool in this frame.
  bool isMissing() const;
  static Tool6d missing();
};

struct Marker3d {
  float x_mm, y_mm, z_mm, reliability;
  bool isMissing() const;  // x, y and z all 0xFF (NDI's SetMissing leaves the reliability)
};

struct ForcePlate {
  float fx, fy, fz, mx, my, mz;
};

struct Event {
  std::uint32_t id;
  std::uint64_t time_us;
  std::uint32_t params[3];
};

struct Component {
  std::uint32_t type = static_cast<std::uint32_t>(ComponentType::Tool6d);
  std::uint32_t frame_number = 0;
  std::uint64_t timestamp_us = 0;
  // The items of this component's type (only the vector matching `type` is used).
  std::vector<Tool6d> tools;
  std::vector<Marker3d> markers;
  std::vector<float> analog;
  std::vector<ForcePlate> plates;
  std::vector<Event> events;
  // Unknown types: the bytes after the 20-byte header, as they came.
  Bytes raw;

  // Bytes this component takes in a payload, header included.
  std::size_t encodedSize() const;
};

struct DataFrame {
  std::vector<Component> components;
  // The first component of this type, or nullptr.
  const Component* find(ComponentType type) const;
};

// The payload (without the 8-byte packet header).
Bytes encodeDataFrame(const DataFrame& frame, ByteOrder order);
// A whole type-3 packet.
Bytes encodeDataFramePacket(const DataFrame& frame, ByteOrder order);

// Decodes a payload of `size` bytes. Throws FormatError; offsets in messages are
// `offset_base` + the offset in the payload (default: packet offsets).
DataFrame decodeDataFrame(const std::uint8_t* payload, std::size_t size, ByteOrder order,
                          std::uint64_t offset_base = kPacketHeaderSize);

}  // namespace emalive::protocol::rtc3d
