// Rig file parser: any JSON either gives a description that validates, or throws FormatError.
#include "protocol/format_error.hpp"
#include "server/core/rig/io/rig_file.hpp"

#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto f = emalive::core::rig::io::parseRigFile(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    if (!f.rig.validate().empty()) std::abort();
  } catch (const emalive::protocol::FormatError&) {
  }
  return 0;
}
