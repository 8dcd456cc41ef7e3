#pragma once
// Source URIs, a contract of the command line and of the configuration:
//   replay:PATH.amp[?speed=1.0&loop=0&start=SECONDS&rate=HZ]   AG500 or AG50x .amp file
//   serial:/dev/ttyUSB0[?baud=921600&flow=none|hardware|software&stall_ms=200]
//   usb:VID:PID[?serial=S&interface=0&endpoint=0x81&transfers=4&size=16384&stall_ms=200]
//   synth:[seed=1&noise=0.0004&rate=200&speed=1&layout=mngu0]   (a leading '?' is accepted too)
//   cs5:HOST[:PORT][?poll_hz=1000&use=amplitudes|positions&rate=HZ&NET]   Carstens cs5recorder, port 30303
//   rtc3d:HOST[:PORT][?frequency=HZ&NET]                              NDI Wave RTC3D server, port 3030
// NET, for both: connect_timeout_ms=2000&stall_ms=200&silence_ms=3000&max_backoff_ms=2000.
// HOST is a name, an IPv4 literal or an IPv6 literal in brackets ([::1]:3030).
// VID and PID are 4 hex digits. Unknown schemes or parameters, malformed numbers and values out
// of range throw SourceUriError naming the part that is wrong.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

#include "drivers/net/tcp_device_source.hpp"

namespace emalive::drivers {

struct SourceUriError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ReplayOptions {
  std::string path;
  double speed = 1.0;    // 0 = as fast as possible
  bool loop = false;
  double start_s = 0.0;  // start position in the file
  double rate_hz = 0.0;  // 0 = from the file (AG50x header) or 200 Hz (AG500)
};

enum class FlowControl { None, Hardware, Software };

struct SerialOptions {
  std::string device;
  unsigned baud = 921600;  // the link needs ~632 kbit/s at 200 Hz with 8N1
  FlowControl flow = FlowControl::None;
  int stall_ms = 200;      // no frame for this long: state Stalled
  int max_backoff_ms = 2000;  // reconnect attempts back off 100 ms, 200 ms, ... up to this
};

struct UsbOptions {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string serial;           // match the iSerialNumber string too, if not empty
  int interface_number = 0;
  std::uint8_t endpoint = 0x81; // bulk IN
  int transfers = 4;            // bulk transfers kept in flight
  int transfer_size = 16384;    // bytes per transfer
  int stall_ms = 200;
  int poll_ms = 250;            // reconnect polling period while the device is absent
};

struct SynthOptions {
  std::uint64_t seed = 1;
  double noise = 0.0;     // amplitude noise, std. dev. in normalised units (1 ADC digit = 1/2500)
  std::string layout = "mngu0";  // sensor layout name, for the simulator (if it takes one)
  double rate_hz = 200.0;
  double speed = 1.0;     // 0 = as fast as possible
};

// What the AG500 layout of cs5 delivers (the AG501 layouts always deliver Carstens' poses: our
// solver models the AG500 only).
enum class Cs5Use { Amplitudes, Positions };

struct Cs5Options {
  NetworkOptions net{"", 30303};
  double poll_hz = 1000;  // `data` polls per second; well above the device rate, repeats are dropped
  Cs5Use use = Cs5Use::Amplitudes;
  double rate_hz = 0;     // the device's sample rate; 0: 200 Hz (AG500) or 250 Hz (AG501) by layout
};

struct Rtc3dOptions {
  NetworkOptions net{"", 3030};
  double frequency_hz = 0;  // 0: StreamFrames AllFrames (every frame); else Frequency:n
};

using SourceSpec = std::variant<ReplayOptions, SerialOptions, UsbOptions, SynthOptions, Cs5Options, Rtc3dOptions>;

// Parses a source URI. Throws SourceUriError.
SourceSpec parseSourceUri(std::string_view uri);

}  // namespace emalive::drivers
