#include "drivers/rtc3d/rtc3d_source.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivers/clock.hpp"
#include "protocol/device/rtc3d_command.hpp"
#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "protocol/device/rtc3d_poses.hpp"
#include "protocol/format_error.hpp"

namespace emalive::drivers {

namespace rtc3d = protocol::rtc3d;

Rtc3dSource::Rtc3dSource(Rtc3dOptions options, rtc3d::ByteOrder byte_order)
    : TcpDeviceSource(options.net), options_(std::move(options)), order_(byte_order) {
  publishDevice();
}

Rtc3dSource::~Rtc3dSource() { stop(); }

double Rtc3dSource::rateHz() const {
  const double nominal = device().nominal_rate_hz;
  return nominal > 0 ? nominal : options_.frequency_hz;
}

void Rtc3dSource::publishDevice() {
  SourceDevice d;
  d.model = "NDI Wave";
  d.frames = protocol::toString(protocol::FrameKind::Poses);
  // The data frames' tool count once frames come, the parameters' until then.
  const int n = sensors_ > 0 ? sensors_ : static_cast<int>(labels_.size());
  d.sensors = n;
  d.transmitters = 0;
  if (n > 0) d.layout = std::to_string(n) + " tools (6D)";
  d.nominal_rate_hz = device_rate_hz_ > 0 ? device_rate_hz_ : options_.frequency_hz;
  // One name per tool: the parameters' labels, "SensorK" where they give none.
  d.labels = labels_;
  d.labels.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    if (d.labels[static_cast<std::size_t>(i)].empty()) d.labels[static_cast<std::size_t>(i)] = "Sensor" + std::to_string(i + 1);
  d.peer = peer();
  setDevice(std::move(d));
}

void Rtc3dSource::sendCommand(const std::string& text) {
  const rtc3d::Bytes b = rtc3d::encodeTextPacket(rtc3d::PacketType::Command, text);
  send(std::string(b.begin(), b.end()));
}

void Rtc3dSource::onConnected() {
  splitter_.reset();
  streamed_on_this_connection_ = false;
  sendCommand("Version 1.0");
  sendCommand(rtc3d::setByteOrderCommand(order_));
  sendCommand("SendParameters All");
  sendCommand(rtc3d::streamFramesCommand(options_.frequency_hz));
}

void Rtc3dSource::onStopping() {
  stopping_ = true;
  sendCommand("StreamFrames Stop");
  sendCommand("Bye");
}

void Rtc3dSource::onDisconnected() {
  // A connection that ended inside a packet lost that packet: count it (the cause - the peer
  // closing, a read error, the silence watchdog - is already the status reason). Not at stop().
  if (!stopping_ && !splitter_.failed() && splitter_.bufferedBytes() > 0) addDecodeError();
  splitter_.reset();
}

void Rtc3dSource::onBytes(const std::uint8_t* data, std::size_t n) {
  try {
    splitter_.feed(data, n, [this](const rtc3d::PacketView& p) { handlePacket(p); });
  } catch (const protocol::FormatError& e) {
    // Framing lost: nothing marks where the next packet starts.
    addDecodeError();
    dropConnection(std::string("RTC3D framing from ") + peer() + ": " + e.what() + "; reconnecting");
  }
}

void Rtc3dSource::handlePacket(const rtc3d::PacketView& p) {
  switch (p.type) {
    case static_cast<std::uint32_t>(rtc3d::PacketType::DataFrame):
      handleDataFrame(p);
      break;
    case static_cast<std::uint32_t>(rtc3d::PacketType::Xml):
      handleParameters(rtc3d::packetText(p));
      break;
    case static_cast<std::uint32_t>(rtc3d::PacketType::Error):
      handleDevicePacketError(rtc3d::packetText(p));
      break;
    case static_cast<std::uint32_t>(rtc3d::PacketType::Command):  // replies, "Bye": logged by NDI's client, nothing to do
    case static_cast<std::uint32_t>(rtc3d::PacketType::NoData):   // nothing measured now: the stall watchdog tells
    case static_cast<std::uint32_t>(rtc3d::PacketType::C3dFile):  // never asked for
      break;
    default:
      addDecodeError();
      break;
  }
}

void Rtc3dSource::handleDevicePacketError(const std::string& text) {
  addDecodeError();
  if (!streamed_on_this_connection_) setStatus(status().state, "device error: " + (text.empty() ? std::string("(empty)") : text));
}

void Rtc3dSource::handleParameters(const std::string& xml) {
  try {
    const rtc3d::Parameters p = rtc3d::parseParametersXml(xml);
    labels_ = p.tool_labels;
    if (p.frequency_hz) device_rate_hz_ = *p.frequency_hz;
    publishDevice();
  } catch (const protocol::FormatError&) {
    addDecodeError();
  }
}

bool Rtc3dSource::advanceSeq(std::uint32_t fn) {
  if (!have_frame_) {
    have_frame_ = true;
    last_frame_number_ = fn;
    seq_ = fn;
    return true;
  }
  const std::uint32_t step = fn - last_frame_number_;  // modulo 2^32: wrap-around is a step forward
  if (step == 0) {
    addRepeat();
    return false;
  }
  last_frame_number_ = fn;
  if (step >= 0x80000000u) {
    // Backwards: the device restarted its numbering (or another device answers on the port).
    addCounterReset();
    resetRateMeter();
    seq_ += 1;
    return true;
  }
  std::uint64_t slots = step;
  if (options_.frequency_hz > 0 && device_rate_hz_ > options_.frequency_hz) {
    const double stride = device_rate_hz_ / options_.frequency_hz;
    slots = static_cast<std::uint64_t>(std::max(1.0, std::round(static_cast<double>(step) / stride)));
  }
  if (slots > 1) addGap(slots - 1);
  seq_ += slots;
  return true;
}

void Rtc3dSource::handleDataFrame(const rtc3d::PacketView& p) {
  const std::int64_t now_ns = steadyNowNs();
  protocol::Frame f;
  try {
    const rtc3d::DataFrame df = rtc3d::decodeDataFrame(p.payload, p.payload_size, order_);
    f = rtc3d::poseFrameFromDataFrame(df);
  } catch (const protocol::FormatError&) {
    addDecodeError();
    return;
  }
  if (!advanceSeq(f.device.counter)) return;
  f.seq = seq_;
  f.t_received_ns = now_ns;
  if (f.sensors != sensors_) {
    sensors_ = f.sensors;
    publishDevice();
  }
  streamed_on_this_connection_ = true;
  deliver(f);
  noteFrame();
}

std::unique_ptr<FrameSource> makeRtc3dSource(const Rtc3dOptions& options) { return std::make_unique<Rtc3dSource>(options); }

}  // namespace emalive::drivers
