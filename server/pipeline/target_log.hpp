#pragma once
// The biofeedback log beside a recording (NNNN.targets.jsonl, docs/biofeedback.md): one JSON
// object per line — the target set whenever it is set, every target event as streamed (the
// same text), trial_end events carrying each trial's summary. `emalive targets-report` reads it.
//
// append() (the processing thread) only queues the line; a writer thread of its own writes and
// flushes, so a slow disk never holds up processing. The file is created with its first line
// (a recording without targets gets none). A full queue (10,000 lines) drops lines, counted.
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>

namespace emalive::server {

class TargetLog {
 public:
  explicit TargetLog(std::filesystem::path path);
  ~TargetLog();  // stop()
  TargetLog(const TargetLog&) = delete;
  TargetLog& operator=(const TargetLog&) = delete;

  void append(std::string line);  // any thread; without the trailing newline
  // Writes what is queued, fsyncs and closes; idempotent.
  void stop();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t linesWritten() const;
  std::uint64_t dropped() const;
  std::string error() const;  // the first write error ("" if none), naming the file

 private:
  void writerLoop();
  bool writeLines(std::deque<std::string>& lines);

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;  // writer thread only
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> queue_;
  bool stopping_ = false;
  std::uint64_t written_ = 0, dropped_ = 0;
  std::string error_;
  std::thread writer_;
};

}  // namespace emalive::server
