#pragma once
// The one error type of every reader and of configuration parsing: it names the file, where in
// it (a byte offset or a 1-based line), what was expected and what was found, so a user can fix
// the input without a debugger.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace emalive::protocol {

class FormatError : public std::runtime_error {
 public:
  // Error at a byte offset of a binary file.
  static FormatError atOffset(std::string file, std::uint64_t offset, std::string expected,
                              std::string found);
  // Error at a 1-based line of a text file.
  static FormatError atLine(std::string file, std::uint64_t line, std::string expected,
                            std::string found);
  // Error about the file as a whole (e.g. cannot open).
  static FormatError inFile(std::string file, std::string expected, std::string found);

  const std::string& file() const { return file_; }
  std::optional<std::uint64_t> offset() const { return offset_; }
  std::optional<std::uint64_t> line() const { return line_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }

 private:
  FormatError(std::string message, std::string file, std::optional<std::uint64_t> offset,
              std::optional<std::uint64_t> line, std::string expected, std::string found);
  std::string file_;
  std::optional<std::uint64_t> offset_;
  std::optional<std::uint64_t> line_;
  std::string expected_;
  std::string found_;
};

}  // namespace emalive::protocol
