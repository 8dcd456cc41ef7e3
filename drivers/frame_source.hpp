#pragma once
// The one interface of every frame source (serial, USB, replay, synthetic), after the tracking
// drivers of libsurvive and Monado: a source owns one thread, pushes frames and status changes
// into a FrameSink, and reports its state and counters to any thread. Nothing escapes the source
// thread: every failure becomes state Error (or Disconnected) with a reason, and counters.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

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
  std::uint64_t bytes_received = 0;  // raw bytes read from the device (link sources)
};

// Where a source delivers. Both calls come from the source's thread and must not block
// (the server's bounded queue, the recorder).
struct FrameSink {
  virtual ~FrameSink() = default;
  virtual void onFrame(const protocol::AmpFrame& frame) = 0;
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
};

// Opens a source from its URI (see source_uri.hpp for the contract). Throws SourceUriError naming
// the wrong part of a bad URI, protocol::FormatError for an unreadable replay file. Does not
// start the source.
std::unique_ptr<FrameSource> openSource(std::string_view uri);

}  // namespace emalive::drivers
