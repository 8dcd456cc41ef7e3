#include "protocol/mesh/mesh_file.hpp"

#include "protocol/format_error.hpp"
#include "protocol/mesh/obj_mesh.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>

namespace emalive::protocol {

namespace {
std::string lowerExtension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}
}  // namespace

Mesh readMeshFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::string ext = lowerExtension(path);
  if (ext != ".obj" && ext != ".ply")
    throw FormatError::inFile(name, "a mesh file ending in .obj or .ply", "'" + ext + "'");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError::inFile(name, "a readable file", "cannot open it");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ext == ".obj" ? readObj(bytes, name) : readPly(bytes, name);
}

void writeMeshFile(const std::filesystem::path& path, const Mesh& mesh, PlyEncoding ply_encoding) {
  const std::string name = path.string();
  const std::string ext = lowerExtension(path);
  if (ext != ".obj" && ext != ".ply")
    throw FormatError::inFile(name, "a mesh file name ending in .obj or .ply", "'" + ext + "'");
  const std::string bytes = ext == ".obj" ? writeObj(mesh) : writePly(mesh, ply_encoding);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FormatError::inFile(name, "a writable file", "cannot create it");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw FormatError::inFile(name, "a writable file", "write failed");
}

}  // namespace emalive::protocol
