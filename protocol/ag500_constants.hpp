#pragma once
// The AG500's fixed shape: 12 sensor channels, 6 transmitters, 200 Hz. Header-only, so that the
// numerical core (server/core) and the frame format share these without linking each other.
namespace emalive::protocol {

constexpr int kAg500Channels = 12;
constexpr int kAg500Transmitters = 6;
constexpr int kAg500ValuesPerFrame = kAg500Channels * kAg500Transmitters;  // 72
constexpr double kAg500RateHz = 200.0;

}  // namespace emalive::protocol
