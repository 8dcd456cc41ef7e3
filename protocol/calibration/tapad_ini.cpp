#include "protocol/calibration/tapad_ini.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "protocol/format_error.hpp"
#include "protocol/read_file.hpp"

namespace emalive::protocol {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

std::array<double, 6> TapadCalibration::effectiveFactors() const {
  std::array<double, 6> f{};
  for (int i = 0; i < 6; ++i) f[i] = factors[i] * polarity[i];
  return f;
}

TapadCalibration parseTapadIni(const std::string& text, const std::string& source) {
  TapadCalibration cal;
  std::istringstream in(text);
  std::string raw;
  std::string section;
  std::uint64_t line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = raw.substr(0, raw.find(';'));
    line = trim(line);
    if (line.empty()) continue;
    if (line.front() == '[') {
      if (line.back() != ']')
        throw FormatError::atLine(source, line_no, "a section header '[name]'", "'" + line + "'");
      section = lower(trim(line.substr(1, line.size() - 2)));
      continue;
    }
    if (section != "tapad") continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      throw FormatError::atLine(source, line_no, "'key = value' in [tapad]", "'" + line + "'");
    const std::string key = lower(trim(line.substr(0, eq)));
    const std::string value = trim(line.substr(eq + 1));
    if (key == "calibration factors") {
      std::istringstream vs(value);
      std::array<double, 6> f{};
      int n = 0;
      std::string tok;
      while (vs >> tok) {
        if (n == 6)
          throw FormatError::atLine(source, line_no, "6 calibration factors", "more than 6");
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0' || !std::isfinite(v) || v <= 0.0)
          throw FormatError::atLine(source, line_no, "a positive finite calibration factor",
                                    "'" + tok + "'");
        f[n++] = v;
      }
      if (n != 6)
        throw FormatError::atLine(source, line_no, "6 calibration factors",
                                  std::to_string(n));
      cal.factors = f;
    } else if (key == "transmitter polarity") {
      std::string signs;
      for (char c : value)
        if (!std::isspace(static_cast<unsigned char>(c))) signs += c;
      if (signs.size() != 6 || signs.find_first_not_of("+-") != std::string::npos)
        throw FormatError::atLine(source, line_no, "6 polarity signs of '+' or '-'",
                                  "'" + value + "'");
      for (int i = 0; i < 6; ++i) cal.polarity[i] = signs[i] == '+' ? 1 : -1;
    }
  }
  return cal;
}

TapadCalibration readTapadIni(const std::string& path) {
  return parseTapadIni(readWholeFile(path, "a readable ag500.ini file"), path);
}

}  // namespace emalive::protocol
