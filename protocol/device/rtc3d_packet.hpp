#pragma once
// RTC3D packets (NDI Wave real-time API, NDI's "Real Time C3D" protocol draft 003): an 8-byte
// header — u32 size (the whole packet, header included), u32 type — always big-endian, then the
// payload. Types: 0 error (text "Error-..."), 1 command (text), 2 XML (text), 3 data frame,
// 4 no data, 5 C3D file. Text payloads are NUL-terminated by NDI's sample client; readers use
// the size and do not require the NUL. A packet is 8 to 50,000 bytes (NDI's sample client's
// PACKET_MAX_SIZE sanity check): anything else cannot be a packet, and since nothing else marks
// where packets begin, a stream with such a size cannot be resynchronised.
// Pure code: no I/O.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "protocol/device/rtc3d_bytes.hpp"

namespace emalive::protocol::rtc3d {

constexpr std::size_t kPacketHeaderSize = 8;
constexpr std::uint32_t kMinPacketSize = 8;
constexpr std::uint32_t kMaxPacketSize = 50000;

enum class PacketType : std::uint32_t {
  Error = 0,
  Command = 1,
  Xml = 2,
  DataFrame = 3,
  NoData = 4,
  C3dFile = 5,
};

// "error", "command", "xml", "data frame", "no data", "c3d file", or "unknown type N".
std::string packetTypeName(std::uint32_t type);

// One whole packet, pointing into the splitter's or the caller's bytes (valid during the call).
struct PacketView {
  std::uint32_t type = 0;
  const std::uint8_t* payload = nullptr;  // after the 8-byte header
  std::size_t payload_size = 0;
  std::uint64_t offset = 0;  // stream offset of the packet's first byte
};

// Header + payload. Nothing here limits the size, so that a test device can send an oversized
// packet on purpose; senders keep packets within kMaxPacketSize.
Bytes encodePacket(std::uint32_t type, const std::uint8_t* payload, std::size_t payload_size);
inline Bytes encodePacket(PacketType type, const Bytes& payload) {
  return encodePacket(static_cast<std::uint32_t>(type), payload.data(), payload.size());
}
// A text packet (command, error, XML): the text and a terminating NUL, as NDI's client sends.
Bytes encodeTextPacket(PacketType type, std::string_view text);
// A packet without payload (type 4, no data).
Bytes encodeEmptyPacket(PacketType type);

// The text of a text payload: up to the first NUL or the end of the payload.
std::string packetText(const std::uint8_t* payload, std::size_t payload_size);
inline std::string packetText(const PacketView& p) { return packetText(p.payload, p.payload_size); }

// Splits a byte stream, arriving in any pieces, into whole packets. A size outside 8..50,000 is
// a framing error: feed() throws FormatError naming the stream offset and the size, and the
// splitter stays failed (feed() then ignores input) until reset(). Packet types are not checked
// here: an unknown type is still a well-framed packet.
class PacketSplitter {
 public:
  using Handler = std::function<void(const PacketView&)>;

  // Calls on_packet for each packet completed by these bytes, in order. on_packet must not
  // throw and must not call back into the splitter.
  void feed(const std::uint8_t* data, std::size_t n, const Handler& on_packet);
  // Forgets any partial packet and a failure (a new connection).
  void reset();
  bool failed() const { return failed_; }
  // Bytes of an incomplete packet held (0 between packets).
  std::size_t bufferedBytes() const { return buf_.size(); }
  // The size announced by the incomplete packet's header; 0 while the header is incomplete.
  std::uint32_t pendingPacketSize() const;
  std::uint64_t packets() const { return packets_; }
  std::uint64_t bytesConsumed() const { return offset_; }

 private:
  std::uint32_t checkedSize(const std::uint8_t* header);

  Bytes buf_;                // the incomplete packet (header first)
  std::uint64_t offset_ = 0; // stream offset of the next packet's first byte
  std::uint64_t packets_ = 0;
  bool failed_ = false;
};

}  // namespace emalive::protocol::rtc3d
