#include "server/log/log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace emalive::logging {

namespace {

spdlog::level::level_enum toSpd(Level l) {
  switch (l) {
    case Level::Trace: return spdlog::level::trace;
    case Level::Debug: return spdlog::level::debug;
    case Level::Info: return spdlog::level::info;
    case Level::Warn: return spdlog::level::warn;
    case Level::Error: return spdlog::level::err;
    case Level::Off: return spdlog::level::off;
  }
  return spdlog::level::info;
}

// Created at first use (thread-safe static): stderr, unbuffered lines, ISO time, the level.
spdlog::logger& logger() {
  static spdlog::logger* const instance = [] {
    auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    static spdlog::logger l("emalive", std::move(sink));
    l.set_pattern("%Y-%m-%dT%H:%M:%S.%e [%l] %v");
    l.flush_on(spdlog::level::trace);  // every line at once: a crash loses nothing
    Level initial = Level::Info;
    if (const char* env = std::getenv("EMALIVE_LOG_LEVEL"))
      if (auto parsed = parseLevel(env)) initial = *parsed;
    l.set_level(toSpd(initial));
    return &l;
  }();
  return *instance;
}

std::string vformat(const char* format, va_list args) {
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  if (n <= 0) return {};
  std::vector<char> buf(static_cast<std::size_t>(n) + 1);
  std::vsnprintf(buf.data(), buf.size(), format, args);
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

}  // namespace

std::optional<Level> parseLevel(std::string_view name) {
  for (Level l : {Level::Trace, Level::Debug, Level::Info, Level::Warn, Level::Error, Level::Off})
    if (name == levelName(l)) return l;
  return std::nullopt;
}

const char* levelName(Level level) {
  switch (level) {
    case Level::Trace: return "trace";
    case Level::Debug: return "debug";
    case Level::Info: return "info";
    case Level::Warn: return "warn";
    case Level::Error: return "error";
    case Level::Off: return "off";
  }
  return "?";
}

void setLevel(Level level) { logger().set_level(toSpd(level)); }

Level level() {
  switch (logger().level()) {
    case spdlog::level::trace: return Level::Trace;
    case spdlog::level::debug: return Level::Debug;
    case spdlog::level::info: return Level::Info;
    case spdlog::level::warn: return Level::Warn;
    case spdlog::level::err:
    case spdlog::level::critical: return Level::Error;
    default: return Level::Off;
  }
}

bool enabled(Level level) { return level != Level::Off && logger().should_log(toSpd(level)); }

void write(Level level, const std::string& message) {
  if (enabled(level)) logger().log(toSpd(level), spdlog::string_view_t(message.data(), message.size()));
}

void logf(Level level, const char* format, ...) {
  if (!enabled(level)) return;
  va_list args;
  va_start(args, format);
  std::string message = vformat(format, args);
  va_end(args);
  logger().log(toSpd(level), spdlog::string_view_t(message.data(), message.size()));
}

void RateLimited::logf(Level level, const char* format, ...) {
  if (!enabled(level)) return;
  const auto now = std::chrono::steady_clock::now();
  std::uint64_t left_out = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (window_start_ && now - *window_start_ < window_) {
      ++suppressed_;
      return;
    }
    left_out = suppressed_;
    suppressed_ = 0;
    window_start_ = now;
  }
  va_list args;
  va_start(args, format);
  std::string message = vformat(format, args);
  va_end(args);
  if (left_out > 0) {
    char tail[96];
    std::snprintf(tail, sizeof tail, " (repeated %llu times in %.0f s)", static_cast<unsigned long long>(left_out),
                  window_.count());
    message += tail;
  }
  logger().log(toSpd(level), spdlog::string_view_t(message.data(), message.size()));
}

std::uint64_t RateLimited::suppressed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return suppressed_;
}

}  // namespace emalive::logging
