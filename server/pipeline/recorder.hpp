#pragma once
// Records a frame source to disk, losslessly: every frame it delivered, as the sweep files of
// the field (RecordingFiles: AG500/AG50x .amp for amplitudes, AG50x .pos for device poses, the
// frame log NNNN.frames for sequence numbers, timestamps, device counters and rotations) under
// the next free number (DIR/0001.*, 0002.*, ...), plus a JSON sidecar of the same name
// (0001.json: source, start time, rate, files and layouts, sequence numbers and the gaps in
// them, counters, status changes). The files are made for the source's frame shape: given in
// the options when the source knows it before its first frame, else taken from the first frame
// (network devices). A frame of another shape (a device reconfigured behind a reconnect) ends
// the recording with an error that says so: one recording holds one shape.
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
// Gaps are not filled: sample i of every file is the i-th frame received; the sidecar lists each
// sequence jump with the sample index where it happened, and the frame log has every frame's
// sequence number and timestamps.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/frame_source.hpp"
#include "server/pipeline/frame_queue.hpp"
#include "server/pipeline/recording_files.hpp"

namespace emalive::server {

struct RecorderOptions {
  std::filesystem::path dir;              // created if missing
  std::string source;                     // the source URI, for the sidecar
  double rate_hz = protocol::kAg500RateHz;
  // The frames' shape, when known before the first frame (files are then created at start);
  // nullopt: from the first frame.
  std::optional<FrameShape> shape = FrameShape{};
  std::size_t queue_frames = 2000;        // 10 s at 200 Hz
  std::chrono::milliseconds sync_interval{1000};
};

struct RecorderStats {
  std::uint64_t frames_written = 0;   // samples in the files (synced or not)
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
  // Optional: the source's rate when the files are created at the first frame (a network
  // device knows it only once connected) and for the sidecar; options.rate_hz otherwise.
  void setRateProvider(std::function<double()> provider);

  void onFrame(const protocol::Frame& frame) override;
  void onStatus(const drivers::SourceStatus& status) override;

  RecorderStats stats() const;
  std::string error() const;  // first write error, empty if none
  // The main data file (NNNN.amp for amplitudes, NNNN.pos for poses); DIR/NNNN until the
  // first frame of a source whose shape was not known at start. Any thread after start().
  std::filesystem::path dataPath() const;
  const std::filesystem::path& stemPath() const { return stem_; }
  const std::filesystem::path& sidecarPath() const { return json_path_; }

  // The next free sweep number in dir (1 if none): one more than the largest NNNN of an .amp,
  // .pos or .json there.
  static int nextSweepNumber(const std::filesystem::path& dir);
  // The shape of the frames a source will deliver, when it knows it before its first frame
  // (replay, synth, serial, USB); nullopt for network devices (RecorderOptions::shape).
  static std::optional<FrameShape> shapeOf(const drivers::FrameSource& source);

 private:
  void writerLoop();
  void append(const protocol::Frame& frame);
  // Writes the buffered samples; on a write error the files are cut back to their last whole
  // sample and recording stops.
  void flushPending();
  // Creates the files for this shape (writer thread, or start()); false (and error_) on failure.
  bool openFiles(const FrameShape& shape);
  void syncNow(bool complete);
  // exclusive: create the sidecar, failing if it exists (start()).
  void writeSidecar(bool complete, bool exclusive = false);
  void fail(const std::string& what);

  RecorderOptions options_;
  FrameQueue queue_;
  std::filesystem::path stem_, json_path_;
  std::unique_ptr<RecordingFiles> files_;  // writer thread (and start()); the path under mutex_
  std::filesystem::path data_path_;        // under mutex_
  std::thread writer_;
  bool started_ = false;
  bool stopped_ = false;
  std::function<drivers::SourceCounters()> counters_provider_;
  std::function<double()> rate_provider_;
  double rateNow() const;

  // Writer thread state (stats_ and error_ also read by others, under mutex_).
  mutable std::mutex mutex_;
  RecorderStats stats_;
  std::string error_;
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
