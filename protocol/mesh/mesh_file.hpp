#pragma once
// Mesh files by extension (.obj, .ply; case-insensitive).
#include "protocol/mesh/mesh.hpp"
#include "protocol/mesh/ply_mesh.hpp"

#include <filesystem>

namespace emalive::protocol {

// Throws FormatError (cannot open, unknown extension, bad content).
Mesh readMeshFile(const std::filesystem::path& path);
// PLY files are written in `ply_encoding`. Throws FormatError when the file cannot be written.
void writeMeshFile(const std::filesystem::path& path, const Mesh& mesh,
                   PlyEncoding ply_encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace emalive::protocol
