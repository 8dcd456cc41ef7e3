#pragma once
// A deforming mesh as a folder of per-frame mesh files plus an index (docs/animate.md):
//   DIR/<prefix>_000000.ply (or .obj), one per frame, zero-padded to six digits (more when a
//   session has a million frames or more), and DIR/frames.csv with the header
//   `frame,sample,time_s,file` (then any extra columns the caller names) so that the time stamps
//   are not lost.
// PLY files are binary little-endian (positions, normals, triangles); OBJ files ASCII with `vn`.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "protocol/mesh/mesh.hpp"

namespace emalive::protocol {

enum class SequenceFormat { Ply, Obj };

class MeshSequenceWriter {
 public:
  // Creates `dir` when missing. `expected_frames` only sets the zero padding (0: six digits).
  // Throws FormatError when the folder or the index cannot be written.
  // `extra_columns` are appended to the index header; write() then takes one value per column.
  MeshSequenceWriter(const std::filesystem::path& dir, SequenceFormat format, std::string prefix = "tongue",
                     std::uint64_t expected_frames = 0, std::vector<std::string> extra_columns = {});
  // Writes the next frame; `sample` is its index in the source session. Throws FormatError on a
  // write failure, std::invalid_argument when `extra` does not match the extra columns.
  void write(const Mesh& mesh, std::uint64_t sample, double time_s, const std::vector<double>& extra = {});
  // Flushes the index; throws FormatError on a write failure. Called by the destructor too
  // (which swallows errors).
  void close();
  ~MeshSequenceWriter();
  MeshSequenceWriter(const MeshSequenceWriter&) = delete;
  MeshSequenceWriter& operator=(const MeshSequenceWriter&) = delete;

  std::uint64_t frames() const { return frames_; }
  std::uint64_t bytesWritten() const { return bytes_; }
  // The file name of frame `frame` (no folder).
  std::string fileName(std::uint64_t frame) const;

 private:
  std::filesystem::path dir_;
  SequenceFormat format_;
  std::string prefix_;
  std::size_t extra_columns_ = 0;
  int digits_ = 6;
  std::ofstream index_;
  std::uint64_t frames_ = 0, bytes_ = 0;
  bool closed_ = false;
};

}  // namespace emalive::protocol
