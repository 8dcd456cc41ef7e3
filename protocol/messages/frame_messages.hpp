#pragma once
// What one processed frame carries to the stream clients (docs/protocol.md): its sequence number
// and timestamps, and every sensor's pose. Plain data, shared by the encoders and decoders.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace emalive::protocol {

// Per-sensor solver outcome, in the wire order of the binary status byte.
enum class CoilStatus : std::uint8_t { Ok = 0, Recovered = 1, Failed = 2, Missing = 3 };
// Ok and Recovered coils carry a position and axis; Failed and Missing ones carry NaN.
constexpr bool hasPose(CoilStatus s) { return s == CoilStatus::Ok || s == CoilStatus::Recovered; }

// "ok", "recovered", "failed", "missing".
const char* toString(CoilStatus status);

struct CoilPose {
  std::array<float, 3> pos_mm{};  // head frame; ignored (sent as NaN / null) unless ok/recovered
  std::array<float, 3> axis{};    // unit vector, head frame
  float rms = 0.0f;               // solver residual, TAPADM units
  CoilStatus status = CoilStatus::Missing;
};

// Sequence number and the four timestamps of a frame. t_device_s is the device clock; the
// others are server wall clock, seconds since the Unix epoch.
struct FrameTimes {
  std::uint64_t seq = 0;
  double t_device_s = 0.0;
  double t_received_s = 0.0;
  double t_processed_s = 0.0;
  double t_sent_s = 0.0;
};

struct CoilFrame {
  FrameTimes times;
  std::vector<CoilPose> sensors;  // in channel order (the hello's sensor index)
};

}  // namespace emalive::protocol
