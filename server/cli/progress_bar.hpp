#pragma once
// A small progress bar for long command-line jobs: one line on stderr, redrawn with '\r' at most
// ~10 times a second. Silent unless both stdout and stderr are terminals, so pipes, log files
// and tests see nothing.
#include <chrono>
#include <cstdint>
#include <string>

namespace emalive::cli {

class ProgressBar {
 public:
  // total: units of work (e.g. samples); 0 = unknown (shows a count only).
  ProgressBar(std::string label, std::uint64_t total);
  ~ProgressBar();  // finishes the line if anything was drawn
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(std::uint64_t done);
  void finish();
  bool enabled() const { return enabled_; }

 private:
  void draw(std::uint64_t done);
  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace emalive::cli
