#pragma once
// The simulated network devices behind `emalive fake-device --protocol cs5|rtc3d`: a TCP server
// on loopback (or any address) that speaks what the real device's server speaks
// (../shared/spec/devices.md, docs/devices.md) while it plays a session from any FrameSource (the
// built-in session, a replay of an .amp or .pos, synth), at that source's rate, with fault
// injection. Tests run every network client against one of these over real loopback TCP.
//
// Threads: the played source's own thread delivers frames into the server; the server's one
// network thread accepts clients and answers or pushes. Both end in stop().
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/frame_source.hpp"

namespace emalive::drivers {

// Faults, each off at 0. "every_s" faults happen once per that many seconds of played frames
// (counted in frames at the source's rate, so they are reproducible); probabilities are drawn
// from a generator seeded with `seed`.
struct FakeDeviceFaults {
  double drop_connection_every_s = 0;  // close the client's connection (the client must reconnect)
  int stall_ms = 0;                    // stop answering / sending for this long ...
  double stall_every_s = 1.0;          // ... once per this many seconds (with stall_ms > 0)
  double truncate_every_s = 0;         // send part of a packet or reply, then close the connection
  double oversize_every_s = 0;         // RTC3D: a packet over 50,000 bytes; cs5: a reply longer than the layout's
  double wrong_size_every_s = 0;       // RTC3D: a component whose size disagrees with its items; cs5: a short reply
  double missing_tool_p = 0;           // per tool and frame: the item is missing (RTC3D all 0xFF, cs5 NaN)
  double counter_jump_every_s = 0;     // the counter / frame number skips `counter_jump` values (frames lost)
  int counter_jump = 5;
  double counter_repeat_every_s = 0;   // cs5: the next poll is answered with the previous sample again
  std::uint64_t seed = 1;
};

// What the server did, for tests and the command's summary line.
struct FakeDeviceStats {
  std::uint64_t frames_played = 0;      // frames taken from the source
  std::uint64_t frames_sent = 0;        // data packets / replies sent with a new sample
  std::uint64_t connections = 0;        // clients accepted
  std::uint64_t dropped_connections = 0;
  std::uint64_t stalls = 0;
  std::uint64_t truncated = 0, oversized = 0, wrong_sized = 0;
  std::uint64_t missing_items = 0;
  std::uint64_t counter_jumps = 0, frames_skipped_by_jumps = 0;
  std::uint64_t repeats = 0;
  std::uint64_t commands = 0;           // commands received
};

struct FakeDeviceOptions {
  std::string listen_address = "127.0.0.1";
  std::uint16_t port = 0;  // 0: any free port (see port())
  // The device to emulate. cs5: "ag500", "ag501-12", "ag501-16", "ag501-24" or "" (chosen from
  // the source: 12 x 6 amplitudes -> ag500, poses -> the smallest AG501 layout that holds them).
  // rtc3d: ignored (the tool count is the source's sensor count).
  std::string device_layout;
  // Sensor names for the device (RTC3D tool labels); empty: the source's, else "Sensor1", ...
  std::vector<std::string> labels;
  // For AG500 amplitude frames: fills frame.poses[0..11].record with a solution of the
  // amplitudes (NaN where none), leaving kind, amplitudes and valid_mask as they are. The
  // emulated device needs poses the source does not have: Carstens' real-time positions of the
  // cs5 AG500 layout, or RTC3D tools from an AG500 session. The program passes the core solver
  // in (drivers never link core). Empty: such poses are sent as missing.
  std::function<void(protocol::Frame& frame)> solve_poses;
  FakeDeviceFaults faults;
  // Start playing the source when the first client connects (cs5) or first asks for frames
  // (RTC3D StreamFrames), rather than at start(): a finite recording then plays from its
  // beginning for that client. `fake-device` does so unless --no-wait.
  bool start_with_first_client = false;
};

class FakeDeviceServer {
 public:
  virtual ~FakeDeviceServer() = default;
  // The bound port (valid after construction: the constructor binds and listens, throwing
  // std::runtime_error naming the address when it cannot).
  virtual std::uint16_t port() const = 0;
  // Starts the played source and the network thread; returns at once.
  virtual void start() = 0;
  // Stops the source, closes every connection, joins. Idempotent.
  virtual void stop() = 0;
  virtual FakeDeviceStats stats() const = 0;  // thread-safe
  // True once a finite source has played its last frame.
  virtual bool finished() const = 0;
};

// The two servers (drivers/cs5/cs5_fake_device.cpp, drivers/rtc3d/rtc3d_fake_device.cpp). They
// take ownership of the source, which must not be started.
std::unique_ptr<FakeDeviceServer> makeCs5FakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options);
std::unique_ptr<FakeDeviceServer> makeRtc3dFakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options);

}  // namespace emalive::drivers
