#pragma once
// The text side of cs5recorder: the greeting and the replies to commands.
//
//   greeting        `200 Welcome` + LF on connect (verified: the IPS Munich / Edinburgh clients
//                   read one line up to LF; one version strips a CR too, so CR LF is accepted)
//   status line     `NNN text`: the last line of a reply; `NNN-text`: more lines follow
//   payload         some replies (Opti-Speech: sprepare, sstart, sstop) carry text lines after
//                   the status lines, ended by a line holding only `.`
//
// Everything beyond the greeting and `200 Ok` (simplestart) is unverified (Opti-Speech 2's
// reading of a manual we do not have), so these parsers accept the grammar without depending on
// it: a line that is not a status line ends the reply as it is (code 0), nothing is an error
// except a line longer than kCs5MaxLineBytes.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace emalive::protocol {

constexpr std::size_t kCs5MaxLineBytes = 4096;

// Splits a byte stream into lines at LF, dropping one CR before it. Lines longer than
// kCs5MaxLineBytes (without LF) make overlong() true and the bytes are discarded.
class Cs5LineSplitter {
 public:
  void feed(const std::uint8_t* data, std::size_t n) { buffer_.append(reinterpret_cast<const char*>(data), n); }
  // The next complete line, if any.
  std::optional<std::string> next();
  bool overlong() const { return overlong_; }
  // Bytes after the last complete line (an incomplete line).
  const std::string& pending() const { return buffer_; }
  // Takes out what is buffered (e.g. binary that followed the greeting) and resets.
  std::string takePending();
  void clear();

 private:
  std::string buffer_;
  std::size_t scanned_ = 0;
  bool overlong_ = false;
};

struct Cs5StatusLine {
  int code = 0;       // 100..999
  bool more = false;  // `NNN-`: more status lines follow
  std::string text;   // after the separator
};

// `NNN text`, `NNN-text` or a bare `NNN`; nullopt for anything else.
std::optional<Cs5StatusLine> parseCs5StatusLine(std::string_view line);

struct Cs5Reply {
  int code = 0;                      // of the last status line; 0: the line was not a status line
  std::string text;                  // the last status line's text (or the whole odd line)
  std::vector<std::string> lines;    // every status line as received
  std::vector<std::string> payload;  // the payload lines (without the closing `.`)
  bool ok() const { return code >= 200 && code < 300; }
  // The status lines joined with " / ", for messages.
  std::string summary() const;
};

// Assembles replies from a byte stream. Whether a reply carries a payload depends on the command
// that caused it: expectPayload() once per command sent, in order, for those that do (a reply
// with no expectation queued has none).
class Cs5ReplyParser {
 public:
  void expectReply(bool with_payload) { expect_.push_back(with_payload); }
  // Feeds bytes; complete replies are appended to out.
  void feed(const std::uint8_t* data, std::size_t n, std::vector<Cs5Reply>& out);
  // A line was too long: the stream is not cs5 text.
  bool overlong() const { return lines_.overlong(); }
  void clear();

 private:
  void takeLine(const std::string& line, std::vector<Cs5Reply>& out);
  Cs5LineSplitter lines_;
  std::deque<bool> expect_;
  Cs5Reply current_;
  bool in_payload_ = false;
};

// The verdict on a greeting reply: "" when it is acceptable (2xx, or a line that is not a
// status line at all: tolerated), else the error text naming what came.
std::string cs5GreetingError(const Cs5Reply& greeting);

// A printable excerpt of bytes (control characters as \n, \xNN), at most max_chars characters.
std::string cs5Printable(std::string_view bytes, std::size_t max_chars = 80);

}  // namespace emalive::protocol
