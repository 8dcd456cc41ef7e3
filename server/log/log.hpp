#pragma once
// One logger for all of emalive (spdlog, to stderr): our messages and WebSocket++'s
// (server/hub/ws_logger.hpp) with levels, `--log-level`, and call sites that may repeat at the
// device rate rate-limited ("… repeated 812 times in 10 s"). docs/configuration.md, "Logging".
//
// Only log.cpp includes spdlog, so this header stays cheap to include everywhere. Messages are
// printf-formatted, and only when their level is enabled. Thread-safe. Not for the numeric hot
// path: the core stays free of I/O.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace emalive::logging {

enum class Level { Trace, Debug, Info, Warn, Error, Off };

// "trace", "debug", "info", "warn", "error", "off"; nullopt for anything else.
std::optional<Level> parseLevel(std::string_view name);
const char* levelName(Level level);
// Default Info; also set from $EMALIVE_LOG_LEVEL at first use.
void setLevel(Level level);
Level level();
bool enabled(Level level);

void write(Level level, const std::string& message);
void logf(Level level, const char* format, ...) __attribute__((format(printf, 2, 3)));

// One call site whose message may repeat at the frame rate (a failing frame, a flapping
// device): the first message of a window is logged, the others in the window are only counted,
// and the next message logged after the window says how many were left out:
//   "processing error on frame 9120: … (repeated 812 times in 10 s)"
// Use one static instance per call site.
class RateLimited {
 public:
  explicit RateLimited(double window_s = 10.0) : window_(std::chrono::duration<double>(window_s)) {}
  void logf(Level level, const char* format, ...) __attribute__((format(printf, 3, 4)));
  // Messages counted but not logged since the last one logged.
  std::uint64_t suppressed() const;

 private:
  mutable std::mutex mutex_;
  std::chrono::duration<double> window_;
  std::optional<std::chrono::steady_clock::time_point> window_start_;
  std::uint64_t suppressed_ = 0;
};

}  // namespace emalive::logging
