#pragma once
// Frame: one sample as it travels from a frame source to processing and recording. A frame is
// either amplitudes (N sensors x T transmitters, the AG500's 12 x 6 or an AG501's N x 9), which
// the solve stage turns into poses, or poses the device solved itself (Carstens' real-time
// positions, the NDI Wave's tools), which pass straight on. Fixed capacity (24 sensors x 9
// transmitters), so frames are copied into queues without allocating.
//
// A default-constructed Frame is an AG500 amplitude frame: 12 sensors x 6 transmitters, every
// channel valid.
#include <array>
#include <cstdint>

#include "protocol/ag500_constants.hpp"
#include "protocol/formats/pos_record.hpp"

namespace emalive::protocol {

constexpr int kMaxSensors = 24;       // AG501's largest layout
constexpr int kMaxTransmitters = 9;   // AG501
constexpr int kMaxAmplitudes = kMaxSensors * kMaxTransmitters;

enum class FrameKind : std::uint8_t {
  Amplitudes,  // amp[] holds sensors x transmitters values: the pipeline solves them
  Poses,       // poses[] holds the device's own solution: the pipeline takes it as it is
};

// "amplitudes" or "poses".
const char* toString(FrameKind kind);

// One sensor's pose as the device reported it. `record` holds the seven float32 values of a
// Carstens position file (x, y, z in mm; phi, theta in degrees; rms; spare), so that a pose
// frame is written to an AG50x .pos without conversion. Devices that report a full rotation
// (the NDI Wave's quaternions) also fill q_wxyz; phi and theta then hold the coil axis that the
// layout's `coil_axis` picks from it. NaN position = no pose for this sensor in this sample.
struct DevicePose {
  PosRecord record{};
  std::array<float, 4> q_wxyz{1.0f, 0.0f, 0.0f, 0.0f};  // tool frame -> device frame
  bool has_rotation = false;
};

// What the device says about a sample besides its data (zero where a device has no such field).
struct DeviceStamp {
  std::uint32_t counter = 0;       // raw device counter (cs5 bits 0-30) or frame number (RTC3D)
  bool sweep_recording = false;    // cs5: bit 31 of the counter word, a sweep is being recorded
  std::uint32_t sweep_number = 0;  // cs5
  std::uint64_t timestamp_us = 0;  // RTC3D: microseconds since the device started streaming
};

struct Frame {
  std::uint64_t seq = 0;           // device sequence number; gaps mean lost frames
  double t_device_s = 0.0;         // device timestamp, seconds since the sweep started
  std::int64_t t_received_ns = 0;  // host steady-clock time at receipt, nanoseconds

  FrameKind kind = FrameKind::Amplitudes;
  std::uint8_t sensors = kAg500Channels;          // N, at most kMaxSensors
  std::uint8_t transmitters = kAg500Transmitters; // T of amp[]; 0 when the frame has no amplitudes
  // Bit c set: channel c is usable (its amplitudes for Amplitudes frames, its pose for Poses).
  std::uint32_t valid_mask = (1u << kAg500Channels) - 1;
  // Normalised amplitudes, value (channel c, transmitter t) at index T c + t (the .amp layout).
  // Pose frames may carry the device's amplitudes too (AG501 over cs5), for the recording.
  std::array<float, kMaxAmplitudes> amp{};
  std::array<DevicePose, kMaxSensors> poses{};  // Poses frames: sensors entries
  // The device's own head-corrected poses (cs5 24-channel layout), for the recording only.
  bool has_head_poses = false;
  std::array<PosRecord, kMaxSensors> head_poses{};
  DeviceStamp device;

  float& at(int channel, int transmitter) { return amp[transmitters * channel + transmitter]; }
  float at(int channel, int transmitter) const { return amp[transmitters * channel + transmitter]; }
  bool channelValid(int channel) const { return channel < 32 && ((valid_mask >> channel) & 1u); }
  bool hasAmplitudes() const { return transmitters > 0; }
  // The AG500's own shape (12 x 6 amplitudes): what the AG500 solver and the device link take.
  bool isAg500Amplitudes() const {
    return kind == FrameKind::Amplitudes && sensors == kAg500Channels && transmitters == kAg500Transmitters;
  }
  int amplitudeCount() const { return int(sensors) * int(transmitters); }
  // An empty pose frame for n sensors: every position NaN, no channel valid, no amplitudes.
  static Frame posesFrame(int n);
};

// Mask with the lowest n bits set (n <= 32).
constexpr std::uint32_t lowBits(int n) { return n >= 32 ? 0xFFFFFFFFu : (1u << n) - 1u; }

}  // namespace emalive::protocol
