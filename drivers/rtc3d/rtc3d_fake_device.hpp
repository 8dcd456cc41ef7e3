#pragma once
// A simulated NDI Wave real-time server (RTC3D, ../shared/spec/devices.md §2) behind
// `emalive fake-device --protocol rtc3d`: it plays any FrameSource at the source's pace to any
// number of TCP clients, answering what the Wave's server answers as far as the public material
// tells, with the faults of FakeDeviceFaults.
//
// Commands (case-insensitive; a packet of another type is answered with an error packet):
//   Version ...                  nothing back (as ematoblender's emulator)
//   SetByteOrder Big/LittleEndian  switches this client's data-frame payloads; nothing back;
//                                another parameter -> error packet
//   SendParameters ...           the parameters XML (tool labels: options.labels, else the
//                                source's device().labels, else Sensor1..N; 6D frequency: the
//                                source's rate), whatever the parameters
//   StreamFrames AllFrames|Frequency:n|FrequencyDivisor:n [components]
//                                pushes every frame / every round(rate / n)-th / every n-th, as
//                                the source plays it; nothing back. Components without 6D (or
//                                All) -> error packet, as is a malformed request. With
//                                options.start_with_first_client, the first one starts the
//                                source (a recording then plays from its start for that client)
//   StreamFrames Stop            stops pushing; nothing back
//   SendCurrentFrame ...         the latest played frame, or a no-data packet before the first
//   Bye                          a command packet "Bye" (NDI's sample client disconnects on
//                                it), then the connection is closed
//   anything else                an error packet "Error-Unknown command: ..."
// Frames: pose frames -> 6D items (the frame's quaternion when it has one, else the smallest
// rotation taking +z onto the phi/theta axis); invalid or NaN sensors -> all-0xFF items;
// amplitude frames -> options.solve_poses first (without it every tool is missing). Frame
// number = the frame's seq (+ counter jumps, mod 2^32), timestamp = t_device_s in us.
//
// Faults ("every_s" in played frames at the source's rate): each applies to the clients that
// are streaming and have already been sent a frame (so they can see it), and is counted once per
// such client — FakeDeviceStats counts exactly what was sent:
//   drop_connection  the connection is closed after the frames already queued (as a server
//                    closing its socket: what it sent still arrives);
//   stall            no frame is sent for stall_ms, then every frame that fell due is sent (none
//                    lost, as after a network hiccup); commands are still answered;
//   truncate         the first half of that frame's packet, then the connection is closed;
//   oversize         a data packet of 50,001 bytes instead of that frame (the client must
//                    reconnect: framing is lost);
//   wrong_size       that frame with its 6D component's size 32 bytes short of its items
//                    (framing intact: the client skips the frame);
//   missing_tool_p   per tool and frame, the item is sent all 0xFF (counted per item sent);
//   counter_jump     frame numbers skip counter_jump values from this frame on.
// frames_sent counts the data frames sent whole and well-formed.
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/fake/fake_device_server.hpp"

namespace emalive::drivers {

class Rtc3dFakeDevice : public FakeDeviceServer {
 public:
  // Binds and listens (throws std::runtime_error naming the address). Takes the source, not
  // started.
  Rtc3dFakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options);
  ~Rtc3dFakeDevice() override;

  std::uint16_t port() const override;
  void start() override;
  void stop() override;
  FakeDeviceStats stats() const override;
  bool finished() const override;

  // Every command received, as sent (trailing NUL removed), from all clients, in order.
  std::vector<std::string> commandsReceived() const;
  // Waits until `count` commands with this first word (case-insensitive) have been received and
  // have taken effect; false on timeout (a hang guard for tests).
  bool waitForCommand(std::string_view name, std::chrono::milliseconds timeout, std::size_t count = 1) const;
  // Clients connected now.
  int clientCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace emalive::drivers
