#pragma once
// The files of one recording (DIR/NNNN.*) and their whole-sample writes, for every frame shape
// a source can deliver (docs/recording.md):
//   AG500 amplitude frames (12 x 6)   NNNN.amp  AG500 .amp (headerless, as Carstens writes it)
//   amplitude frames of N x 9         NNNN.amp  AG50x .amp (V003 header: channels, rate)
//   pose frames of N sensors          NNNN.pos  AG50x .pos (V003 header: channels, rate),
//                                               the device's seven values per sensor as delivered;
//     with the device's amplitudes    NNNN.amp  (AG501 over cs5: N x 9; AG500 use=positions: 12 x 6)
//     with a head-corrected block     NNNN.head.pos (cs5 24-channel layout)
//   every recording                   NNNN.frames  the frame log (protocol/formats/frame_log.hpp):
//                                               seq, timestamps, device counters, rotations
// Sample i of every file belongs to the i-th frame received. The writes keep every file a whole
// number of samples: after a write error every file is cut back to the samples all of them hold.
// Writer thread only (the Recorder's).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/frame.hpp"

namespace emalive::server {

// Writes all n bytes to fd, retrying on EINTR; false on an error (errno set). *done (if given):
// the bytes written before it.
bool writeFully(int fd, const std::uint8_t* data, std::size_t n, std::size_t* done = nullptr);

// What a recording's files are made for: every frame of it must have this shape.
struct FrameShape {
  protocol::FrameKind kind = protocol::FrameKind::Amplitudes;
  int sensors = protocol::kAg500Channels;
  int transmitters = protocol::kAg500Transmitters;  // 0: no amplitudes
  bool head_poses = false;

  static FrameShape of(const protocol::Frame& f) {
    return {f.kind, f.sensors, f.transmitters, f.has_head_poses};
  }
  bool operator==(const FrameShape& o) const {
    return kind == o.kind && sensors == o.sensors && transmitters == o.transmitters && head_poses == o.head_poses;
  }
  // e.g. "poses of 16 sensors with 16 x 9 amplitudes".
  std::string describe() const;
};

class RecordingFiles {
 public:
  // Creates the files at `stem` (DIR/NNNN, without extension), exclusively (O_EXCL). Throws
  // std::runtime_error naming the path, or for a shape no format of the field can hold.
  RecordingFiles(const std::filesystem::path& stem, const FrameShape& shape, double rate_hz);
  ~RecordingFiles();
  RecordingFiles(const RecordingFiles&) = delete;
  RecordingFiles& operator=(const RecordingFiles&) = delete;

  // Buffers one frame (of the shape) in every file.
  void append(const protocol::Frame& frame);
  std::size_t pendingSamples() const { return pending_samples_; }
  // Writes what is buffered. On an error: cuts every file back to the samples all of them hold,
  // and returns the error (naming the file and the cause); empty on success.
  std::string flush();
  // fsync of every file; the error text or empty.
  std::string sync();
  std::uint64_t samplesOnDisk() const { return samples_on_disk_; }
  const FrameShape& shape() const { return shape_; }
  // The main data file: NNNN.amp for amplitude frames, NNNN.pos for pose frames.
  const std::filesystem::path& primaryPath() const { return files_.front().path; }
  // {"amp": "0001.amp", "pos": …, "head_pos": …, "frames": …} and the layout of each.
  nlohmann::json describe() const;

 private:
  struct File {
    std::string role;  // amp, pos, head_pos, frames
    std::filesystem::path path;
    int fd = -1;
    std::uint64_t header_bytes = 0;
    std::uint64_t sample_bytes = 0;
    std::vector<std::uint8_t> pending;
    nlohmann::json layout;
  };
  void open(File& f, const std::string& header);

  FrameShape shape_;
  std::vector<File> files_;  // primary first
  std::size_t pending_samples_ = 0;
  std::uint64_t samples_on_disk_ = 0;
  bool failed_ = false;
};

}  // namespace emalive::server
