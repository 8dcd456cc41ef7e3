// Fuzz target: the frame-source URI parser (drivers/source_uri). Any input either gives a
// source spec or throws SourceUriError naming the wrong part; nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/source_uri.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)emalive::drivers::parseSourceUri(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const emalive::drivers::SourceUriError&) {
  }
  return 0;
}
