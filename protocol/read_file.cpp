#include "protocol/read_file.hpp"

#include <fstream>
#include <sstream>

#include "protocol/format_error.hpp"

namespace emalive::protocol {

std::string readWholeFile(const std::string& path, const std::string& expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError::inFile(path, expected, "cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw FormatError::inFile(path, expected, "a read error");
  return text.str();
}

}  // namespace emalive::protocol
