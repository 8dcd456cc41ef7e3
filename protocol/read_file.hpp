#pragma once
// The whole of a small file (JSON configuration, layouts, calibration, head frames) as a string.
#include <string>

namespace emalive::protocol {

// Throws FormatError naming the file and `expected` (e.g. "a readable JSON file") when it cannot
// be opened or read.
std::string readWholeFile(const std::string& path, const std::string& expected = "a readable file");

}  // namespace emalive::protocol
