#include "protocol/device/rtc3d_packet.hpp"

#include <algorithm>

#include "protocol/format_error.hpp"

namespace emalive::protocol::rtc3d {

std::string packetTypeName(std::uint32_t type) {
  switch (type) {
    case 0: return "error";
    case 1: return "command";
    case 2: return "xml";
    case 3: return "data frame";
    case 4: return "no data";
    case 5: return "c3d file";
    default: return "unknown type " + std::to_string(type);
  }
}

Bytes encodePacket(std::uint32_t type, const std::uint8_t* payload, std::size_t payload_size) {
  Bytes out;
  out.reserve(kPacketHeaderSize + payload_size);
  appendU32(out, static_cast<std::uint32_t>(kPacketHeaderSize + payload_size), ByteOrder::BigEndian);
  appendU32(out, type, ByteOrder::BigEndian);
  if (payload_size > 0) out.insert(out.end(), payload, payload + payload_size);
  return out;
}

Bytes encodeTextPacket(PacketType type, std::string_view text) {
  Bytes payload(text.begin(), text.end());
  payload.push_back(0);
  return encodePacket(type, payload);
}

Bytes encodeEmptyPacket(PacketType type) { return encodePacket(static_cast<std::uint32_t>(type), nullptr, 0); }

std::string packetText(const std::uint8_t* payload, std::size_t payload_size) {
  const std::uint8_t* end = std::find(payload, payload + payload_size, std::uint8_t(0));
  return std::string(reinterpret_cast<const char*>(payload), static_cast<std::size_t>(end - payload));
}

std::uint32_t PacketSplitter::checkedSize(const std::uint8_t* header) {
  const std::uint32_t size = loadU32(header, ByteOrder::BigEndian);
  if (size < kMinPacketSize || size > kMaxPacketSize) {
    failed_ = true;
    throw FormatError::atOffset("RTC3D stream", offset_,
                                "a packet size from " + std::to_string(kMinPacketSize) + " to " +
                                    std::to_string(kMaxPacketSize) + " bytes (header included)",
                                "size " + std::to_string(size) + " (type " + std::to_string(loadU32(header + 4, ByteOrder::BigEndian)) + ")");
  }
  return size;
}

std::uint32_t PacketSplitter::pendingPacketSize() const {
  return buf_.size() >= kPacketHeaderSize ? loadU32(buf_.data(), ByteOrder::BigEndian) : 0;
}

void PacketSplitter::reset() {
  buf_.clear();
  failed_ = false;
}

void PacketSplitter::feed(const std::uint8_t* data, std::size_t n, const Handler& on_packet) {
  std::size_t i = 0;
  while (i < n && !failed_) {
    if (!buf_.empty()) {
      // Completing a packet that began in an earlier piece: the header first, then the rest.
      if (buf_.size() < kPacketHeaderSize) {
        const std::size_t take = std::min(kPacketHeaderSize - buf_.size(), n - i);
        buf_.insert(buf_.end(), data + i, data + i + take);
        i += take;
        if (buf_.size() < kPacketHeaderSize) break;
        checkedSize(buf_.data());  // throws on a bad size
      }
      const std::size_t size = loadU32(buf_.data(), ByteOrder::BigEndian);
      const std::size_t take = std::min(size - buf_.size(), n - i);
      buf_.insert(buf_.end(), data + i, data + i + take);
      i += take;
      if (buf_.size() < size) break;
      PacketView v{loadU32(buf_.data() + 4, ByteOrder::BigEndian), buf_.data() + kPacketHeaderSize,
                   size - kPacketHeaderSize, offset_};
      offset_ += size;
      ++packets_;
      on_packet(v);
      buf_.clear();
      continue;
    }
    // Nothing pending: take whole packets straight from the caller's bytes.
    if (n - i < kPacketHeaderSize) {
      buf_.assign(data + i, data + n);
      break;
    }
    const std::size_t size = checkedSize(data + i);
    if (n - i < size) {
      buf_.assign(data + i, data + n);
      break;
    }
    PacketView v{loadU32(data + i + 4, ByteOrder::BigEndian), data + i + kPacketHeaderSize,
                 size - kPacketHeaderSize, offset_};
    offset_ += size;
    ++packets_;
    i += size;
    on_packet(v);
  }
}

}  // namespace emalive::protocol::rtc3d
