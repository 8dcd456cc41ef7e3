#include "protocol/anim/mesh_sequence_writer.hpp"

#include <cstdio>
#include <stdexcept>

#include "protocol/format_error.hpp"
#include "protocol/mesh/obj_mesh.hpp"
#include "protocol/mesh/ply_mesh.hpp"

namespace emalive::protocol {

MeshSequenceWriter::MeshSequenceWriter(const std::filesystem::path& dir, SequenceFormat format, std::string prefix,
                                       std::uint64_t expected_frames, std::vector<std::string> extra_columns)
    : dir_(dir), format_(format), prefix_(std::move(prefix)), extra_columns_(extra_columns.size()) {
  for (std::uint64_t n = 1000000; n <= expected_frames && digits_ < 19; n *= 10) ++digits_;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (!std::filesystem::is_directory(dir_))
    throw FormatError::inFile(dir_.string(), "a folder for the frame files", ec ? ec.message() : "not a folder");
  const std::filesystem::path index = dir_ / "frames.csv";
  index_.open(index, std::ios::binary | std::ios::trunc);
  if (!index_) throw FormatError::inFile(index.string(), "a writable file", "cannot create it");
  index_ << "frame,sample,time_s,file";
  for (const std::string& c : extra_columns) index_ << ',' << c;
  index_ << '\n';
}

MeshSequenceWriter::~MeshSequenceWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::string MeshSequenceWriter::fileName(std::uint64_t frame) const {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%0*llu", digits_, static_cast<unsigned long long>(frame));
  return prefix_ + "_" + digits + (format_ == SequenceFormat::Ply ? ".ply" : ".obj");
}

void MeshSequenceWriter::write(const Mesh& mesh, std::uint64_t sample, double time_s, const std::vector<double>& extra) {
  if (extra.size() != extra_columns_) throw std::invalid_argument("mesh sequence: wrong number of extra index values");
  const std::string name = fileName(frames_);
  const std::filesystem::path path = dir_ / name;
  const std::string bytes = format_ == SequenceFormat::Ply ? writePly(mesh, PlyEncoding::BinaryLittleEndian) : writeObj(mesh);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FormatError::inFile(path.string(), "a writable file", "cannot create it");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw FormatError::inFile(path.string(), "a writable file", "write failed");
  char time[32];
  std::snprintf(time, sizeof time, "%.6f", time_s);
  index_ << frames_ << ',' << sample << ',' << time << ',' << name;
  for (double v : extra) {
    char value[32];
    std::snprintf(value, sizeof value, "%.9g", v);
    index_ << ',' << value;
  }
  index_ << '\n';
  ++frames_;
  bytes_ += bytes.size();
}

void MeshSequenceWriter::close() {
  if (closed_) return;
  closed_ = true;
  index_.close();
  if (!index_) throw FormatError::inFile((dir_ / "frames.csv").string(), "a writable file", "write failed");
}

}  // namespace emalive::protocol
