#include "protocol/device/cs5_text.hpp"

#include <cstdio>

namespace emalive::protocol {

std::optional<std::string> Cs5LineSplitter::next() {
  const std::size_t lf = buffer_.find('\n', scanned_);
  if (lf == std::string::npos) {
    scanned_ = buffer_.size();
    if (buffer_.size() > kCs5MaxLineBytes) {
      overlong_ = true;
      buffer_.clear();
      scanned_ = 0;
    }
    return std::nullopt;
  }
  std::size_t end = lf;
  if (end > 0 && buffer_[end - 1] == '\r') --end;
  std::string line = buffer_.substr(0, end);
  buffer_.erase(0, lf + 1);
  scanned_ = 0;
  if (line.size() > kCs5MaxLineBytes) {
    overlong_ = true;
    return std::nullopt;
  }
  return line;
}

std::string Cs5LineSplitter::takePending() {
  std::string out;
  out.swap(buffer_);
  scanned_ = 0;
  return out;
}

void Cs5LineSplitter::clear() {
  buffer_.clear();
  scanned_ = 0;
  overlong_ = false;
}

std::optional<Cs5StatusLine> parseCs5StatusLine(std::string_view line) {
  if (line.size() < 3) return std::nullopt;
  for (int i = 0; i < 3; ++i)
    if (line[static_cast<std::size_t>(i)] < '0' || line[static_cast<std::size_t>(i)] > '9') return std::nullopt;
  Cs5StatusLine s;
  s.code = (line[0] - '0') * 100 + (line[1] - '0') * 10 + (line[2] - '0');
  if (s.code < 100) return std::nullopt;
  if (line.size() == 3) return s;
  if (line[3] != ' ' && line[3] != '-') return std::nullopt;
  s.more = line[3] == '-';
  s.text = std::string(line.substr(4));
  return s;
}

std::string Cs5Reply::summary() const {
  std::string s;
  for (const auto& l : lines) s += (s.empty() ? "" : " / ") + l;
  return s;
}

void Cs5ReplyParser::feed(const std::uint8_t* data, std::size_t n, std::vector<Cs5Reply>& out) {
  lines_.feed(data, n);
  while (auto line = lines_.next()) takeLine(*line, out);
}

void Cs5ReplyParser::takeLine(const std::string& line, std::vector<Cs5Reply>& out) {
  if (in_payload_) {
    if (line == ".") {
      in_payload_ = false;
      out.push_back(std::move(current_));
      current_ = Cs5Reply();
    } else {
      current_.payload.push_back(line);
    }
    return;
  }
  // Empty lines between replies carry nothing.
  if (line.empty() && current_.lines.empty()) return;
  current_.lines.push_back(line);
  const std::optional<Cs5StatusLine> status = parseCs5StatusLine(line);
  if (status && status->more) return;
  current_.code = status ? status->code : 0;
  current_.text = status ? status->text : line;
  const bool payload = !expect_.empty() && expect_.front();
  if (!expect_.empty()) expect_.pop_front();
  if (payload) {
    in_payload_ = true;
    return;
  }
  out.push_back(std::move(current_));
  current_ = Cs5Reply();
}

void Cs5ReplyParser::clear() {
  lines_.clear();
  expect_.clear();
  current_ = Cs5Reply();
  in_payload_ = false;
}

std::string cs5GreetingError(const Cs5Reply& greeting) {
  if (greeting.code == 0 || greeting.ok()) return "";
  return "greeting '" + cs5Printable(greeting.summary()) + "' is not a 2xx reply (expected '200 Welcome')";
}

std::string cs5Printable(std::string_view bytes, std::size_t max_chars) {
  std::string out;
  for (char ch : bytes) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c >= 0x20 && c < 0x7F) out += static_cast<char>(c);
    else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      out += b;
    }
  }
  return out;
}

}  // namespace emalive::protocol
