// CRC-32 of the device link: zlib's crc32 (IEEE 802.3 polynomial, reflected, init and final
// xor 0xFFFFFFFF; crc32("123456789") = 0xCBF43926).
#include <zlib.h>

#include "protocol/link/link_format.hpp"

namespace emalive::protocol::link {

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths; feed in chunks so any size_t works.
  while (size > 0) {
    uInt chunk = size > 0x40000000u ? 0x40000000u : static_cast<uInt>(size);
    crc = ::crc32(crc, data, chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace emalive::protocol::link
