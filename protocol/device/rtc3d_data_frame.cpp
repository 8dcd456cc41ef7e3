#include "protocol/device/rtc3d_data_frame.hpp"

#include <cstring>
#include <string>

#include "protocol/format_error.hpp"

namespace emalive::protocol::rtc3d {
namespace {

constexpr const char* kWhat = "RTC3D data frame";
constexpr std::uint32_t kAllOnes = 0xFFFFFFFFu;

std::uint32_t bitsOf(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

float floatOfBits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}

std::string typeName(std::uint32_t type) {
  switch (type) {
    case 1: return "3D";
    case 2: return "analog";
    case 3: return "force";
    case 4: return "6D";
    case 5: return "event";
    default: return "type " + std::to_string(type);
  }
}

std::size_t itemCount(const Component& c) {
  switch (c.type) {
    case 1: return c.markers.size();
    case 2: return c.analog.size();
    case 3: return c.plates.size();
    case 4: return c.tools.size();
    case 5: return c.events.size();
    default: return 0;
  }
}

void appendItems(Bytes& out, const Component& c, ByteOrder o) {
  switch (c.type) {
    case 1:
      for (const Marker3d& m : c.markers) {
        appendF32(out, m.x_mm, o);
        appendF32(out, m.y_mm, o);
        appendF32(out, m.z_mm, o);
        appendF32(out, m.reliability, o);
      }
      break;
    case 2:
      for (float v : c.analog) appendF32(out, v, o);
      break;
    case 3:
      for (const ForcePlate& f : c.plates)
        for (float v : {f.fx, f.fy, f.fz, f.mx, f.my, f.mz}) appendF32(out, v, o);
      break;
    case 4:
      for (const Tool6d& t : c.tools)
        for (float v : {t.q0, t.qx, t.qy, t.qz, t.x_mm, t.y_mm, t.z_mm, t.rms_error}) appendF32(out, v, o);
      break;
    case 5:
      for (const Event& e : c.events) {
        appendU32(out, e.id, o);
        appendU64(out, e.time_us, o);
        for (std::uint32_t v : e.params) appendU32(out, v, o);
      }
      break;
    default:
      break;
  }
}

void readItems(Component& c, const std::uint8_t* p, std::size_t n, ByteOrder o) {
  switch (c.type) {
    case 1:
      c.markers.resize(n);
      for (Marker3d& m : c.markers) {
        m = {loadF32(p, o), loadF32(p + 4, o), loadF32(p + 8, o), loadF32(p + 12, o)};
        p += kMarker3dSize;
      }
      break;
    case 2:
      c.analog.resize(n);
      for (float& v : c.analog) {
        v = loadF32(p, o);
        p += kAnalogSize;
      }
      break;
    case 3:
      c.plates.resize(n);
      for (ForcePlate& f : c.plates) {
        f = {loadF32(p, o), loadF32(p + 4, o), loadF32(p + 8, o), loadF32(p + 12, o), loadF32(p + 16, o), loadF32(p + 20, o)};
        p += kForceSize;
      }
      break;
    case 4:
      c.tools.resize(n);
      for (Tool6d& t : c.tools) {
        t = {loadF32(p, o),      loadF32(p + 4, o),  loadF32(p + 8, o),  loadF32(p + 12, o),
             loadF32(p + 16, o), loadF32(p + 20, o), loadF32(p + 24, o), loadF32(p + 28, o)};
        p += kTool6dSize;
      }
      break;
    case 5:
      c.events.resize(n);
      for (Event& e : c.events) {
        e.id = loadU32(p, o);
        e.time_us = loadU64(p + 4, o);
        for (int k = 0; k < 3; ++k) e.params[k] = loadU32(p + 12 + 4 * k, o);
        p += kEventSize;
      }
      break;
    default:
      break;
  }
}

}  // namespace

std::size_t itemSize(std::uint32_t component_type) {
  switch (component_type) {
    case 1: return kMarker3dSize;
    case 2: return kAnalogSize;
    case 3: return kForceSize;
    case 4: return kTool6dSize;
    case 5: return kEventSize;
    default: return 0;
  }
}

bool Tool6d::isMissing() const {
  for (float v : {q0, qx, qy, qz, x_mm, y_mm, z_mm, rms_error})
    if (bitsOf(v) != kAllOnes) return false;
  return true;
}

Tool6d Tool6d::missing() {
  const float m = floatOfBits(kAllOnes);
  return {m, m, m, m, m, m, m, m};
}

bool Marker3d::isMissing() const {
  return bitsOf(x_mm) == kAllOnes && bitsOf(y_mm) == kAllOnes && bitsOf(z_mm) == kAllOnes;
}

std::size_t Component::encodedSize() const {
  const std::size_t isz = itemSize(type);
  return isz == 0 ? kComponentHeaderSize + raw.size() : kComponentHeaderSize + 4 + itemCount(*this) * isz;
}

const Component* DataFrame::find(ComponentType type) const {
  for (const Component& c : components)
    if (c.type == static_cast<std::uint32_t>(type)) return &c;
  return nullptr;
}

Bytes encodeDataFrame(const DataFrame& frame, ByteOrder order) {
  std::size_t total = 4;
  for (const Component& c : frame.components) total += c.encodedSize();
  Bytes out;
  out.reserve(total);
  appendU32(out, static_cast<std::uint32_t>(frame.components.size()), order);
  for (const Component& c : frame.components) {
    appendU32(out, static_cast<std::uint32_t>(c.encodedSize()), order);
    appendU32(out, c.type, order);
    appendU32(out, c.frame_number, order);
    appendU64(out, c.timestamp_us, order);
    if (itemSize(c.type) == 0) {
      out.insert(out.end(), c.raw.begin(), c.raw.end());
    } else {
      appendU32(out, static_cast<std::uint32_t>(itemCount(c)), order);
      appendItems(out, c, order);
    }
  }
  return out;
}

Bytes encodeDataFramePacket(const DataFrame& frame, ByteOrder order) {
  const Bytes payload = encodeDataFrame(frame, order);
  return encodePacket(PacketType::DataFrame, payload);
}

DataFrame decodeDataFrame(const std::uint8_t* p, std::size_t size, ByteOrder order, std::uint64_t base) {
  if (size < 4)
    throw FormatError::atOffset(kWhat, base, "a u32 component count (4 bytes)", std::to_string(size) + " bytes");
  const std::uint32_t count = loadU32(p, order);
  // Every component takes at least its 20-byte header: refuse a count that cannot fit before
  // allocating anything for it.
  const std::size_t fit = (size - 4) / kComponentHeaderSize;
  if (count > fit)
    throw FormatError::atOffset(kWhat, base, "at most " + std::to_string(fit) + " components in " + std::to_string(size) + " bytes",
                                std::to_string(count) + " components");
  DataFrame frame;
  frame.components.reserve(count);
  std::size_t at = 4;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::size_t left = size - at;
    if (left < kComponentHeaderSize)
      throw FormatError::atOffset(kWhat, base + at, "the 20-byte header of component " + std::to_string(k),
                                  std::to_string(left) + " bytes left");
    Component c;
    const std::uint32_t csize = loadU32(p + at, order);
    c.type = loadU32(p + at + 4, order);
    c.frame_number = loadU32(p + at + 8, order);
    c.timestamp_us = loadU64(p + at + 12, order);
    if (csize < kComponentHeaderSize || csize > left)
      throw FormatError::atOffset(kWhat, base + at,
                                  "a size from 20 to " + std::to_string(left) + " bytes for component " + std::to_string(k) +
                                      " (" + typeName(c.type) + ")",
                                  "size " + std::to_string(csize));
    const std::size_t isz = itemSize(c.type);
    if (isz == 0) {
      c.raw.assign(p + at + kComponentHeaderSize, p + at + csize);
    } else {
      if (csize < kComponentHeaderSize + 4)
        throw FormatError::atOffset(kWhat, base + at,
                                    "a size of at least 24 bytes (header and item count) for " + typeName(c.type) + " component " +
                                        std::to_string(k),
                                    "size " + std::to_string(csize));
      const std::uint32_t n = loadU32(p + at + kComponentHeaderSize, order);
      const std::uint64_t expected = kComponentHeaderSize + 4 + std::uint64_t(n) * isz;
      if (expected != csize)
        throw FormatError::atOffset(kWhat, base + at,
                                    "size " + std::to_string(expected) + " (24 + " + std::to_string(n) + " x " + std::to_string(isz) +
                                        " bytes) for " + typeName(c.type) + " component " + std::to_string(k) + " with " +
                                        std::to_string(n) + " items",
                                    "size " + std::to_string(csize));
      readItems(c, p + at + kComponentHeaderSize + 4, n, order);
    }
    frame.components.push_back(std::move(c));
    at += csize;
  }
  if (at != size)
    throw FormatError::atOffset(kWhat, base + at, "the end of the data frame after " + std::to_string(count) + " components",
                                std::to_string(size - at) + " more bytes");
  return frame;
}

}  // namespace emalive::protocol::rtc3d
