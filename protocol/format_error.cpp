#include "protocol/format_error.hpp"

#include <utility>

namespace emalive::protocol {

FormatError::FormatError(std::string message, std::string file,
                         std::optional<std::uint64_t> offset, std::optional<std::uint64_t> line,
                         std::string expected, std::string found)
    : std::runtime_error(std::move(message)),
      file_(std::move(file)),
      offset_(offset),
      line_(line),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

static std::string describe(const std::string& file, const std::string& where,
                            const std::string& expected, const std::string& found) {
  std::string m = file + where + ": expected " + expected;
  if (!found.empty()) m += ", found " + found;
  return m;
}

FormatError FormatError::atOffset(std::string file, std::uint64_t offset, std::string expected,
                                  std::string found) {
  std::string m = describe(file, " at byte " + std::to_string(offset), expected, found);
  return FormatError(std::move(m), std::move(file), offset, std::nullopt, std::move(expected),
                     std::move(found));
}

FormatError FormatError::atLine(std::string file, std::uint64_t line, std::string expected,
                                std::string found) {
  std::string m = describe(file, " line " + std::to_string(line), expected, found);
  return FormatError(std::move(m), std::move(file), std::nullopt, line, std::move(expected),
                     std::move(found));
}

FormatError FormatError::inFile(std::string file, std::string expected, std::string found) {
  std::string m = describe(file, "", expected, found);
  return FormatError(std::move(m), std::move(file), std::nullopt, std::nullopt,
                     std::move(expected), std::move(found));
}

}  // namespace emalive::protocol
