#pragma once
// Stanford PLY, `format ascii 1.0`, `binary_little_endian 1.0` or `binary_big_endian 1.0`.
// Reads the `vertex` element's x y z (and nx ny nz when all three are present) and the `face`
// element's `vertex_indices` / `vertex_index` list (polygons fan-triangulated); other
// properties and elements are skipped. Scalar types: char uchar short ushort int uint float
// double and their int8 … float64 spellings. Bad input throws FormatError with the line (header,
// ASCII body) or byte offset (binary body).
#include "protocol/mesh/mesh.hpp"

#include <string>
#include <string_view>

namespace emalive::protocol {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

Mesh readPly(std::string_view bytes, const std::string& file_name = "<ply>");
// Vertices as float x y z [nx ny nz], faces as uchar count + int indices.
std::string writePly(const Mesh& mesh, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace emalive::protocol
