#include "server/pipeline/target_log.hpp"

#include <cerrno>
#include <cstring>
#include <unistd.h>

namespace emalive::server {
namespace {
constexpr std::size_t kMaxQueuedLines = 10000;
}

TargetLog::TargetLog(std::filesystem::path path) : path_(std::move(path)), writer_([this] { writerLoop(); }) {}

TargetLog::~TargetLog() { stop(); }

void TargetLog::append(std::string line) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    if (queue_.size() >= kMaxQueuedLines) {
      ++dropped_;
      return;
    }
    queue_.push_back(std::move(line));
  }
  wake_.notify_one();
}

void TargetLog::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !writer_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_one();
  if (writer_.joinable()) writer_.join();
}

bool TargetLog::writeLines(std::deque<std::string>& lines) {
  if (!file_) {
    file_ = std::fopen(path_.c_str(), "ab");
    if (!file_) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = path_.string() + ": cannot create: " + std::strerror(errno);
      return false;
    }
  }
  for (const std::string& l : lines)
    if (std::fwrite(l.data(), 1, l.size(), file_) != l.size() || std::fputc('\n', file_) == EOF) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = path_.string() + ": write failed: " + std::strerror(errno);
      return false;
    }
  if (std::fflush(file_) != 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = path_.string() + ": write failed: " + std::strerror(errno);
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  written_ += lines.size();
  return true;
}

void TargetLog::writerLoop() {
  bool failed = false;
  for (;;) {
    std::deque<std::string> lines;
    bool last;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      lines.swap(queue_);
      last = stopping_;
    }
    if (!lines.empty() && !failed) failed = !writeLines(lines);
    if (last) break;
  }
  if (file_) {
    ::fsync(::fileno(file_));
    std::fclose(file_);
    file_ = nullptr;
  }
}

std::uint64_t TargetLog::linesWritten() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::uint64_t TargetLog::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::string TargetLog::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace emalive::server
