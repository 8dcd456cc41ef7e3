#pragma once
// AmpFrame: one AG500 amplitude sample as it travels from a frame source to processing.
#include <array>
#include <cstdint>

namespace emalive::protocol {

constexpr int kAg500Channels = 12;
constexpr int kAg500Transmitters = 6;
constexpr int kAg500ValuesPerFrame = kAg500Channels * kAg500Transmitters;  // 72
constexpr double kAg500RateHz = 200.0;

struct AmpFrame {
  std::uint64_t seq = 0;          // device sequence number; gaps mean lost frames
  double t_device_s = 0.0;        // device timestamp, seconds since the sweep started
  std::int64_t t_received_ns = 0; // host steady-clock time at receipt, nanoseconds
  // Normalised amplitudes, value (channel c, transmitter t) at index 6 c + t (the .amp layout).
  std::array<float, kAg500ValuesPerFrame> amp{};
  std::uint16_t valid_mask = 0x0FFF;  // bit c set: channel c's amplitudes are valid

  float& at(int channel, int transmitter) { return amp[6 * channel + transmitter]; }
  float at(int channel, int transmitter) const { return amp[6 * channel + transmitter]; }
  bool channelValid(int channel) const { return (valid_mask >> channel) & 1u; }
};

}  // namespace emalive::protocol
