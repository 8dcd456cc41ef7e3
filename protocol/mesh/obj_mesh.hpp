#pragma once
// Wavefront OBJ: `v x y z [w]`, `vn x y z`, `f` with `i`, `i/t`, `i/t/n`, `i//n` corners and
// negative (relative) indices, each referring to an earlier `v`/`vn`; polygons are
// fan-triangulated. Per-corner normals become per-vertex normals (the last corner naming a vertex
// wins); unless every vertex got one, the mesh has no normals. Ignored statements: vt, vp, o, g, s, usemtl, mtllib, l, p, comments. Anything else, a bad
// number or an index out of range throws FormatError with the line.
#include "protocol/mesh/mesh.hpp"

#include <string>
#include <string_view>

namespace emalive::protocol {

Mesh readObj(std::string_view text, const std::string& file_name = "<obj>");
std::string writeObj(const Mesh& mesh);

}  // namespace emalive::protocol
