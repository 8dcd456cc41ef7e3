#pragma once
// A plain triangle mesh as read from or written to OBJ / PLY files: positions, optional
// per-vertex normals (empty, or one per vertex), triangles (polygons are fan-triangulated on
// read). Units are whatever the file holds (emalive's rigs use mm).
#include <array>
#include <cstdint>
#include <vector>

namespace emalive::protocol {

struct Mesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 3>> normals;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

}  // namespace emalive::protocol
