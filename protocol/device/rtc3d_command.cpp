#include "protocol/device/rtc3d_command.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "protocol/device/rtc3d_xml.hpp"

namespace emalive::protocol::rtc3d {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\0'; }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::optional<double> positive(std::string_view text) {
  const std::string t(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v) || v <= 0) return std::nullopt;
  return v;
}

}  // namespace

Command parseCommand(std::string_view text) {
  Command c;
  std::size_t i = 0;
  bool first = true;
  while (i < text.size()) {
    while (i < text.size() && isSpace(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !isSpace(text[i])) ++i;
    if (i == start) break;
    const std::string_view word = text.substr(start, i - start);
    if (first) c.name = lower(word);
    else c.args.emplace_back(word);
    first = false;
  }
  return c;
}

StreamRequest parseStreamFrames(const Command& command) {
  StreamRequest r;
  bool mode_given = false, component_given = false, six = false;
  for (const std::string& a : command.args) {
    const std::string l = lower(a);
    if (l == "stop" || l == "allframes") {
      if (mode_given) r.error = "two frame selections ('" + a + "')";
      r.mode = l == "stop" ? StreamMode::Stop : StreamMode::AllFrames;
      mode_given = true;
    } else if (l.rfind("frequency:", 0) == 0 || l.rfind("frequencydivisor:", 0) == 0) {
      if (mode_given) r.error = "two frame selections ('" + a + "')";
      const bool divisor = l.rfind("frequencydivisor:", 0) == 0;
      const std::optional<double> v = positive(std::string_view(a).substr(divisor ? 17 : 10));
      if (!v || (divisor && std::floor(*v) != *v)) {
        r.error = "'" + a + "': " + (divisor ? "FrequencyDivisor:n needs a whole n >= 1" : "Frequency:n needs a number n > 0");
      } else {
        r.mode = divisor ? StreamMode::FrequencyDivisor : StreamMode::Frequency;
        r.value = *v;
      }
      mode_given = true;
    } else if (l == "3d" || l == "analog" || l == "force" || l == "events" || l == "6d" || l == "all") {
      component_given = true;
      six = six || l == "6d" || l == "all";
    } else {
      r.error = "unknown StreamFrames parameter '" + a + "'";
    }
  }
  if (!mode_given && r.error.empty()) r.error = "no frame selection (AllFrames, Frequency:n, FrequencyDivisor:n or Stop)";
  r.wants_6d = !component_given || six;
  return r;
}

std::string streamFramesCommand(double frequency_hz) {
  if (frequency_hz <= 0) return "StreamFrames AllFrames 6D";
  char b[64];
  if (std::floor(frequency_hz) == frequency_hz && frequency_hz < 1e9)
    std::snprintf(b, sizeof b, "%.0f", frequency_hz);
  else
    std::snprintf(b, sizeof b, "%g", frequency_hz);
  return std::string("StreamFrames Frequency:") + b + " 6D";
}

std::string setByteOrderCommand(ByteOrder order) { return std::string("SetByteOrder ") + toString(order); }

std::optional<ByteOrder> parseByteOrder(const Command& command) {
  if (command.args.size() != 1) return std::nullopt;
  if (equalsIgnoreCase(command.args[0], "BigEndian")) return ByteOrder::BigEndian;
  if (equalsIgnoreCase(command.args[0], "LittleEndian")) return ByteOrder::LittleEndian;
  return std::nullopt;
}

}  // namespace emalive::protocol::rtc3d
