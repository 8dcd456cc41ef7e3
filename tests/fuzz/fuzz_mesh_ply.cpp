// PLY reader (all three encodings): parses into a consistent mesh or throws FormatError; a parsed
// mesh survives a write/read round trip.
#include "protocol/format_error.hpp"
#include "protocol/mesh/ply_mesh.hpp"

#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emalive::protocol;
  try {
    const Mesh m = readPly(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.ply");
    for (const auto& t : m.triangles)
      for (auto i : t)
        if (i >= m.positions.size()) std::abort();
    if (!m.normals.empty() && m.normals.size() != m.positions.size()) std::abort();
    const Mesh back = readPly(writePly(m, PlyEncoding::BinaryBigEndian));
    if (back.positions != m.positions || back.triangles != m.triangles) std::abort();
  } catch (const FormatError&) {
  }
  return 0;
}
