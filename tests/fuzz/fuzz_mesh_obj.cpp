// OBJ reader: any input either parses into a consistent mesh or throws FormatError.
#include "protocol/format_error.hpp"
#include "protocol/mesh/obj_mesh.hpp"

#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto m = emalive::protocol::readObj(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.obj");
    for (const auto& t : m.triangles)
      for (auto i : t)
        if (i >= m.positions.size()) std::abort();
    if (!m.normals.empty() && m.normals.size() != m.positions.size()) std::abort();
  } catch (const emalive::protocol::FormatError&) {
  }
  return 0;
}
