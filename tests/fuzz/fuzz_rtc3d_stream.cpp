// Fuzz target of the RTC3D codec (protocol/device): arbitrary bytes go through the packet
// splitter in pseudo-random pieces; every packet's payload is decoded as a data frame in both
// byte orders, read as parameters XML and as a command. Nothing may crash or throw anything but
// FormatError; whatever decodes must re-encode to the same bytes; the splitter must account for
// every byte; pose frames must hold only finite poses in their valid bits.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "protocol/device/rtc3d_command.hpp"
#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_packet.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "protocol/device/rtc3d_poses.hpp"
#include "protocol/format_error.hpp"

using namespace emalive::protocol;
using namespace emalive::protocol::rtc3d;

namespace {

void checkDataFrame(const std::uint8_t* p, std::size_t n, ByteOrder order) {
  DataFrame df;
  try {
    df = decodeDataFrame(p, n, order);
  } catch (const FormatError&) {
    return;
  }
  const Bytes again = encodeDataFrame(df, order);
  if (again.size() != n || !std::equal(again.begin(), again.end(), p)) std::abort();
  try {
    const Frame f = poseFrameFromDataFrame(df);
    if (f.sensors > kMaxSensors) std::abort();
    for (int i = 0; i < f.sensors; ++i) {
      if (!f.channelValid(i)) continue;
      const PosRecord& r = f.poses[static_cast<std::size_t>(i)].record;
      if (!std::isfinite(r.x_mm) || !std::isfinite(r.y_mm) || !std::isfinite(r.z_mm) || !std::isfinite(r.phi_deg) ||
          !std::isfinite(r.theta_deg))
        std::abort();
    }
    if (f.valid_mask & ~lowBits(f.sensors)) std::abort();
  } catch (const FormatError&) {
  }
}

void checkText(const std::uint8_t* p, std::size_t n) {
  const std::string text = packetText(p, n);
  try {
    const Parameters params = parseParametersXml(text);
    // What we generate from what we read must read back to the same labels.
    const Parameters again = parseParametersXml(makeParametersXml(params));
    if (again.tool_labels != params.tool_labels || again.server_name != params.server_name) std::abort();
  } catch (const FormatError&) {
  }
  const Command c = parseCommand(text);
  if (c.is("streamframes")) (void)parseStreamFrames(c);
  (void)parseByteOrder(c);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PacketSplitter splitter;
  std::uint64_t packet_bytes = 0;  // bytes of the packets the current splitter delivered
  std::uint32_t state = size > 0 ? data[0] * 2654435761u + 1 : 1;
  std::size_t at = 0;
  while (at < size) {
    state = state * 1103515245u + 12345u;
    const std::size_t n = std::min<std::size_t>(1 + (state >> 16) % 2048, size - at);
    try {
      splitter.feed(data + at, n, [&](const PacketView& v) {
        packet_bytes += kPacketHeaderSize + v.payload_size;
        if (v.payload_size + kPacketHeaderSize > kMaxPacketSize) std::abort();
        checkDataFrame(v.payload, v.payload_size, ByteOrder::BigEndian);
        checkDataFrame(v.payload, v.payload_size, ByteOrder::LittleEndian);
        checkText(v.payload, v.payload_size);
      });
    } catch (const FormatError&) {
      if (!splitter.failed()) std::abort();
      // A client reconnects after lost framing: go on with a fresh stream from the next piece.
      if (splitter.bytesConsumed() != packet_bytes) std::abort();
      splitter = PacketSplitter();
      packet_bytes = 0;
      at += n;
      continue;
    }
    at += n;
  }
  if (!splitter.failed() && splitter.bytesConsumed() != packet_bytes) std::abort();
  if (splitter.bufferedBytes() >= kMaxPacketSize) std::abort();
  return 0;
}
