#pragma once
// The one interface of every frame source (cs5 and RTC3D network devices, serial, USB, replay,
// synthetic), after the tracking
// drivers of libsurvive and Monado: a source owns one thread, pushes frames and status changes
// into a FrameSink, and reports its state and counters to any thread. Nothing escapes the source
// thread: every failure becomes state Error (or Disconnected) with a reason, and counters.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/frame.hpp"

namespace emalive::drivers {

enum class SourceState { Connecting, Streaming, Stalled, Disconnected, Error };

// "connecting", "streaming", "stalled", "disconnected", "error".
const char* toString(SourceState state);

struct SourceStatus {
  SourceState state = SourceState::Connecting;
  std::string reason;  // why (empty while all is well), e.g. "open /dev/ttyUSB0: No such file"
};

struct SourceCounters {
  std::uint64_t frames = 0;          // frames delivered to the sink
  std::uint64_t gaps = 0;            // sequence jumps (frames lost before reaching us)
  std::uint64_t missing_frames = 0;  // frames skipped by those jumps
  std::uint64_t crc_errors = 0;      // link frames dropped for a bad CRC (or bad header)
  std::uint64_t resyncs = 0;         // times the link decoder discarded bytes to find a frame
  std::uint64_t reconnects = 0;      // successful reconnections after a loss of the device
  std::uint64_t bytes_received = 0;  // raw bytes read from the device (link and network sources)
  std::uint64_t repeats = 0;         // samples delivered again by a polled device (cs5), dropped
  std::uint64_t decode_errors = 0;   // device replies or packets that could not be decoded, dropped
  std::uint64_t stalls = 0;          // times the source went from streaming to stalled
  std::uint64_t counter_resets = 0;  // device counter went backwards (device restarted): not a gap
};

// What a source knows of its device: the `device` object of the status. Fields a source cannot
// know stay empty or zero.
struct SourceDevice {
  std::string model;         // e.g. "AG500", "AG501", "NDI Wave", "replay", "synth"
  std::string layout;        // e.g. "12 sensors x 6 transmitters (960-byte replies)"; empty until known
  std::string frames;        // "amplitudes" or "poses"; empty until known
  int sensors = 0;
  int transmitters = 0;      // amplitude values per sensor; 0 for pose-only devices
  double nominal_rate_hz = 0;   // what the device is set to (options, file header)
  double measured_rate_hz = 0;  // measured from device timestamps or counters; 0 until known
  bool has_sweep = false;       // the device reports a sweep state (cs5)
  bool sweep_recording = false; // cs5: the device is recording a sweep
  std::uint32_t sweep_number = 0;
  std::vector<std::string> labels;  // sensor names the device reports (RTC3D tool labels)
  std::string peer;             // host:port of a network device
};

// Where a source delivers. Both calls come from the source's thread and must not block
// (the server's bounded queue, the recorder).
struct FrameSink {
  virtual ~FrameSink() = default;
  virtual void onFrame(const protocol::Frame& frame) = 0;
  virtual void onStatus(const SourceStatus& status) = 0;
};

// Replay only. Thread-safe; takes effect before the next frame.
struct PlaybackControl {
  virtual ~PlaybackControl() = default;
  virtual void setSpeed(double factor) = 0;  // 1 = real rate, 0 = as fast as possible
  virtual void pause(bool paused) = 0;
  virtual void seek(double seconds) = 0;     // position in the file, from its start
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;  // implementations stop first
  // Spawns the source's one thread and returns at once. Call once.
  virtual void start(FrameSink& sink) = 0;
  // Joins the thread; idempotent; no sink callback after it returns.
  virtual void stop() = 0;
  virtual SourceStatus status() const = 0;      // thread-safe
  virtual SourceCounters counters() const = 0;  // thread-safe
  virtual PlaybackControl* playback() { return nullptr; }
  // Nominal frame rate (Hz) if the source knows it, else 0.
  virtual double rateHz() const { return 0.0; }
  // True once a finite source (a replay without loop) has delivered its last frame.
  virtual bool finished() const { return false; }
  // What the source knows of its device (thread-safe).
  virtual SourceDevice device() const = 0;
  // SCHED_FIFO priority for the source's thread (0: normal), applied by that thread itself when
  // it delivers its first frame (drivers/thread_priority.hpp). Call before start().
  virtual void setRealtimePriority(int /*priority*/) {}
  // Length of a finite recording (replay), seconds; nullopt for live devices.
  virtual std::optional<double> durationS() const { return std::nullopt; }
  // The kind of frames this source delivers, when it is known before the first frame (replay,
  // synth, serial, USB); nullopt for network devices, which learn it from the device.
  virtual std::optional<protocol::FrameKind> frameKind() const { return std::nullopt; }
};

}  // namespace emalive::drivers
