#pragma once
// The NDI Wave as a live source, through its real-time server (RTC3D protocol, TCP port 3030;
// ../shared/spec/devices.md §2, docs/devices.md):
//
//   on connect   sends `Version 1.0`, `SetByteOrder BigEndian` (the protocol's default, so a
//                server that ignores the command still matches), `SendParameters All`, then
//                `StreamFrames AllFrames 6D` (or `StreamFrames Frequency:n 6D` with the
//                frequency option) and never waits for a reply: NDI's sample client reads every
//                packet type at any time on one thread, ematoblender's emulator answers none of
//                these but SendParameters;
//   XML          tool labels -> device().labels (the sensor names) and, until data frames give
//                it, the sensor count; 6D frequency -> nominal rate;
//   data frame   the first 6D component -> one pose frame (protocol/device/rtc3d_poses.hpp);
//                seq = the unwrapped frame number (u32 wrap-around continues), a forward jump
//                counts a gap of exactly the frames skipped, a step back is a restarted device
//                (counted as a counter reset; seq keeps increasing), a repeated frame number is
//                dropped (counted as a repeat); t_device_s = timestamp (us) x 1e-6, from which
//                SourceBase measures the rate;
//   command, no-data and C3D packets   accepted at any time and ignored;
//   error packet (type 0, "Error-...")   counted in decode_errors (the device refused or could
//                not answer something); before the first frame its text also becomes the status
//                reason, so that a refused StreamFrames shows why nothing streams; never fatal;
//   unknown packet type, undecodable data frame (good framing)   counted decode error, skipped
//                (the frame's number is then missing: the next frame counts it as a gap);
//   bad framing (a size outside 8..50,000)   counted decode error, then the connection is dropped
//                and re-opened: nothing marks packet starts, so the stream cannot resynchronise;
//   connection ended inside a packet   counted decode error (the partial packet), reconnect.
// With the frequency option, frame numbers advance by the device rate / frequency per frame (a
// Wave decimating keeps its own numbering): once the parameters give the device's rate, seq
// counts frames as delivered (step / stride) so that only real losses count as gaps.
// stop() sends `StreamFrames Stop` and `Bye` (up to 200 ms to go out, TcpDeviceSource).
#include <memory>
#include <string>
#include <vector>

#include "drivers/net/tcp_device_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/device/rtc3d_bytes.hpp"
#include "protocol/device/rtc3d_packet.hpp"

namespace emalive::drivers {

class Rtc3dSource : public TcpDeviceSource {
 public:
  // byte_order: what to ask the server for (SetByteOrder) and decode; the URI has no option for
  // it (big-endian, the protocol's default), tests use little-endian too.
  explicit Rtc3dSource(Rtc3dOptions options,
                       protocol::rtc3d::ByteOrder byte_order = protocol::rtc3d::ByteOrder::BigEndian);
  ~Rtc3dSource() override;

  // The device's 6D frequency from its parameters, else the frequency option, else 0.
  double rateHz() const override;

 private:
  void onConnected() override;
  void onBytes(const std::uint8_t* data, std::size_t n) override;
  void onDisconnected() override;
  void onStopping() override;

  void sendCommand(const std::string& text);
  void handlePacket(const protocol::rtc3d::PacketView& packet);
  void handleParameters(const std::string& xml);
  void handleDataFrame(const protocol::rtc3d::PacketView& packet);
  void handleDevicePacketError(const std::string& text);
  // Advances seq for this frame number; false for a repeated one (drop the frame).
  bool advanceSeq(std::uint32_t frame_number);
  void publishDevice();

  Rtc3dOptions options_;
  const protocol::rtc3d::ByteOrder order_;
  protocol::rtc3d::PacketSplitter splitter_;
  // Source thread only:
  bool stopping_ = false;
  bool have_frame_ = false;   // a frame has been delivered (seq state below is valid)
  bool streamed_on_this_connection_ = false;
  std::uint32_t last_frame_number_ = 0;
  std::uint64_t seq_ = 0;
  double device_rate_hz_ = 0;    // from the parameters
  int sensors_ = 0;              // tools in the last frame
  std::vector<std::string> labels_;  // from the parameters, one per tool they list
};

// The rtc3d: source for openSource().
std::unique_ptr<FrameSource> makeRtc3dSource(const Rtc3dOptions& options);

}  // namespace emalive::drivers
