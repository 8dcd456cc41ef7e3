#pragma once
// Line-by-line reading of text formats (Carstens .txt, EST ASCII, BVH) on top of the buffered
// binary reader, with a cap on the line length so that a binary file fed to a text reader costs
// bounded memory and yields a FormatError naming the line, never a huge allocation.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/formats/binary_file.hpp"

namespace emalive::protocol::detail {

class TextLineReader {
 public:
  TextLineReader(BinaryFileReader& file, std::size_t max_line_bytes = 1 << 20);
  // Next line without its "\n" (and without a trailing "\r"); false at end of file.
  bool next(std::string& line);
  std::uint64_t lineNumber() const { return line_; }  // 1-based number of the last line read
  std::uint64_t lineOffset() const { return line_offset_; }  // byte offset where it started

 private:
  BinaryFileReader& file_;
  std::size_t max_;
  std::uint64_t line_ = 0;
  std::uint64_t line_offset_ = 0;
  std::vector<char> chunk_;
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
};

// Splits on spaces and tabs, dropping empty fields.
void splitFields(std::string_view line, std::vector<std::string_view>& out);
// Parses a float32: decimal, optionally "nan"/"NaN"/"-nan"/"inf" (any case). False on garbage.
bool parseFloat(std::string_view token, float& out);
bool parseDouble(std::string_view token, double& out);
bool parseInt64(std::string_view token, long long& out);
// Shortest decimal text that parses back to the same float ("23.91", not "23.9099998"); NaN as
// "nan".
std::string formatFloat(float value);
// A token shown in an error message: printable ASCII, quoted, cut at 40 characters.
std::string quoteForMessage(std::string_view text);

}  // namespace emalive::protocol::detail
