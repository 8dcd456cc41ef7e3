#include "protocol/formats/text_lines.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "protocol/format_error.hpp"

namespace emalive::protocol::detail {

TextLineReader::TextLineReader(BinaryFileReader& file, std::size_t max_line_bytes)
    : file_(file), max_(max_line_bytes), chunk_(64 * 1024) {
  line_offset_ = file.offset();
}

bool TextLineReader::next(std::string& line) {
  line.clear();
  std::uint64_t start = file_.offset() - (end_ - begin_);
  bool any = false;
  for (;;) {
    if (begin_ == end_) {
      if (eof_) break;
      end_ = file_.read(chunk_.data(), chunk_.size());
      begin_ = 0;
      if (end_ == 0) {
        eof_ = true;
        break;
      }
    }
    any = true;
    const char* b = chunk_.data() + begin_;
    const void* nl = std::memchr(b, '\n', end_ - begin_);
    std::size_t take = nl ? static_cast<const char*>(nl) - b : end_ - begin_;
    if (line.size() + take > max_)
      throw FormatError::atLine(file_.path(), line_ + 1,
                                "a text line of at most " + std::to_string(max_) + " bytes",
                                "a longer one (binary data?)");
    line.append(b, take);
    begin_ += take;
    if (nl) {
      ++begin_;
      break;
    }
  }
  if (!any) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  ++line_;
  line_offset_ = start;
  return true;
}

void splitFields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0, n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < n && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

static bool equalsNoCase(std::string_view a, const char* b) {
  std::size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return true;
}

bool parseDouble(std::string_view token, double& out) {
  if (token.empty() || token.size() > 64) return false;
  std::string_view t = token;
  bool neg = false;
  if (t[0] == '-' || t[0] == '+') {
    neg = t[0] == '-';
    t.remove_prefix(1);
  }
  if (equalsNoCase(t, "nan")) {
    out = std::nan("");
    return true;
  }
  if (equalsNoCase(t, "inf") || equalsNoCase(t, "infinity")) {
    out = neg ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  // Only decimal notation: digits, one dot, optional exponent (strtod would also take hex).
  for (char c : t)
    if (!((c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+'))
      return false;
  char buf[72];
  std::memcpy(buf, token.data(), token.size());
  buf[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(buf, &end);
  if (end != buf + token.size()) return false;
  out = v;  // overflow gives +-HUGE_VAL, which callers reject as Inf
  return true;
}

bool parseFloat(std::string_view token, float& out) {
  double d;
  if (!parseDouble(token, d)) return false;
  out = static_cast<float>(d);
  return true;
}

bool parseInt64(std::string_view token, long long& out) {
  if (token.empty() || token.size() > 18) return false;  // 18 digits cannot overflow
  long long v = 0;
  std::size_t i = 0;
  bool neg = false;
  if (token[0] == '-' || token[0] == '+') {
    neg = token[0] == '-';
    i = 1;
    if (token.size() == 1) return false;
  }
  for (; i < token.size(); ++i) {
    if (token[i] < '0' || token[i] > '9') return false;
    v = v * 10 + (token[i] - '0');
  }
  out = neg ? -v : v;
  return true;
}

std::string formatFloat(float value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, static_cast<double>(value));
    if (std::strtof(buf, nullptr) == value) break;
  }
  return buf;
}

std::string quoteForMessage(std::string_view text) {
  std::string out = "'";
  std::size_t n = 0;
  for (char c : text) {
    if (++n > 40) {
      out += "...";
      break;
    }
    unsigned char u = static_cast<unsigned char>(c);
    if (u >= 32 && u < 127) {
      out += c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    }
  }
  return out + "'";
}

}  // namespace emalive::protocol::detail
