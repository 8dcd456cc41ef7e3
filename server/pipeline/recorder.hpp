#pragma once
// Records a frame source to disk: the raw amplitudes as an AG500 .amp sweep (DIR/0001.amp,
// 0002.amp, ...: the next free number) plus a JSON sidecar of the same name (0001.json: source,
// start time, rate, layout, sequence numbers and the gaps in them, counters, status changes).
//
// Threads: the Recorder is a FrameSink. onFrame() (the source's thread) only pushes into a
// bounded queue (DropNewest, counted), so a slow disk never stalls acquisition. Its own writer
// thread drains the queue, writes whole samples, and every sync interval (and on stop) writes the
// buffered samples, fsyncs the .amp file and replaces the sidecar atomically (write, fsync,
// rename). A kill -9 therefore loses at most the last interval and leaves a .amp of whole samples
// and a complete sidecar (with "complete": false). A write error (disk full, file size limit)
// cuts the .amp back to its last whole sample, stops writing, and is reported by error(), in
// the sidecar ("error") and on stderr, naming the file and the cause.
//
// Gaps are not filled: sample i of the .amp is the i-th frame received; the sidecar lists each
// sequence jump with the sample index where it happened, so times can be rebuilt.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/frame_source.hpp"
#include "server/pipeline/frame_queue.hpp"

namespace emalive::server {

struct RecorderOptions {
  std::filesystem::path dir;              // created if missing
  std::string source;                     // the source URI, for the sidecar
  double rate_hz = protocol::kAg500RateHz;
  std::size_t queue_frames = 2000;        // 10 s at 200 Hz
  std::chrono::milliseconds sync_interval{1000};
};

struct RecorderStats {
  std::uint64_t frames_written = 0;   // samples in the .amp file (synced or not)
  std::uint64_t frames_synced = 0;    // samples known to be on disk
  std::uint64_t frames_dropped = 0;   // lost to queue overflow
  std::uint64_t gaps = 0;             // sequence jumps seen by the recorder
  std::uint64_t syncs = 0;
};

class Recorder : public drivers::FrameSink {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder() override;  // stops
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Creates the folder and the files, writes a first sidecar, starts the writer thread. Throws
  // std::runtime_error naming the path on failure.
  void start();
  // Drains the queue, writes and syncs everything, writes the final sidecar ("complete": true),
  // joins the writer. Idempotent. Throws nothing; a write error is reported by error().
  void stop();

  // Optional: a function the writer calls at each sync to include the source's counters.
  void setCountersProvider(std::function<drivers::SourceCounters()> provider);

  void onFrame(const protocol::AmpFrame& frame) override;
  void onStatus(const drivers::SourceStatus& status) override;

  RecorderStats stats() const;
  std::string error() const;  // first write error, empty if none
  const std::filesystem::path& ampPath() const { return amp_path_; }
  const std::filesystem::path& sidecarPath() const { return json_path_; }

  // The next free sweep number in dir (1 if none): one more than the largest NNNN.amp.
  static int nextSweepNumber(const std::filesystem::path& dir);

 private:
  void writerLoop();
  void append(const protocol::AmpFrame& frame);
  // Writes pending_; on a write error truncates to the last whole sample and stops recording.
  void flushPending();
  void syncNow(bool complete);
  void writeSidecar(bool complete);
  void fail(const std::string& what);

  RecorderOptions options_;
  FrameQueue queue_;
  std::filesystem::path amp_path_, json_path_;
  int fd_ = -1;
  std::thread writer_;
  bool started_ = false;
  bool stopped_ = false;
  std::function<drivers::SourceCounters()> counters_provider_;

  // Writer thread state (stats_ and error_ also read by others, under mutex_).
  mutable std::mutex mutex_;
  RecorderStats stats_;
  std::string error_;
  std::vector<std::uint8_t> pending_;  // whole samples not yet written
  std::uint64_t samples_on_disk_ = 0;  // whole samples written successfully
  bool write_failed_ = false;          // after a write error nothing more is written
  bool have_frame_ = false;
  std::uint64_t first_seq_ = 0, last_seq_ = 0;
  double first_t_device_s_ = 0, last_t_device_s_ = 0;
  std::int64_t first_t_received_ns_ = 0, last_t_received_ns_ = 0;
  nlohmann::json gaps_ = nlohmann::json::array();
  nlohmann::json status_events_ = nlohmann::json::array();
  std::string start_time_utc_;
  std::int64_t start_steady_ns_ = 0;
  bool stopping_ = false;
};

}  // namespace emalive::server
