#include "protocol/mesh/obj_mesh.hpp"

#include "protocol/format_error.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace emalive::protocol {

namespace {

struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  std::uint64_t line = 0;
  bool next(std::string_view& out) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    out = text.substr(pos, end - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = end + 1;
    ++line;
    return true;
  }
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; }

// Splits on blanks; at most `max` tokens (the rest is ignored by callers as needed).
std::size_t tokenize(std::string_view s, std::string_view* tok, std::size_t max) {
  std::size_t n = 0, i = 0;
  while (i < s.size() && n < max) {
    while (i < s.size() && isSpace(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && !isSpace(s[j])) ++j;
    tok[n++] = s.substr(i, j - i);
    i = j;
  }
  return n;
}

std::string shown(std::string_view s) {
  std::string r(s.substr(0, 40));
  if (s.size() > 40) r += "...";
  return "'" + r + "'";
}

float parseFloat(std::string_view t, const std::string& file, std::uint64_t line) {
  double v = 0.0;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (!t.empty() && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || !std::isfinite(v) || std::abs(v) > 3.0e38)
    throw FormatError::atLine(file, line, "a finite number", shown(t));
  return static_cast<float>(v);
}

long parseIndex(std::string_view t, std::size_t count, const char* what, const std::string& file,
                std::uint64_t line) {
  long v = 0;
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || p != t.data() + t.size() || v == 0)
    throw FormatError::atLine(file, line, std::string("a non-zero ") + what + " index",
                              shown(t));
  const long n = static_cast<long>(count);
  const long idx = v > 0 ? v - 1 : n + v;
  if (idx < 0 || idx >= n)
    throw FormatError::atLine(file, line,
                              std::string(what) + " index within the " + std::to_string(n) +
                                  " defined so far",
                              std::to_string(v));
  return idx;
}

}  // namespace

Mesh readObj(std::string_view text, const std::string& file) {
  Mesh mesh;
  std::vector<std::array<float, 3>> file_normals;
  std::vector<long> vertex_normal;  // per vertex: index into file_normals, -1 = none
  LineReader reader{text};
  std::string_view line;
  constexpr std::size_t kMaxTokens = 4096;
  std::vector<std::string_view> tok(kMaxTokens);
  std::vector<std::array<long, 2>> corners;
  while (reader.next(line)) {
    const std::size_t n = tokenize(line, tok.data(), kMaxTokens);
    if (n == 0 || tok[0][0] == '#') continue;
    const std::string_view key = tok[0];
    if (key == "v" || key == "vn") {
      if (n < 4 || (key == "v" && n > 5) || (key == "vn" && n > 4))
        throw FormatError::atLine(file, reader.line,
                                  std::string(key) + (key == "v" ? " x y z [w]" : " x y z"),
                                  std::to_string(n - 1) + " values");
      const std::array<float, 3> p{parseFloat(tok[1], file, reader.line),
                                   parseFloat(tok[2], file, reader.line),
                                   parseFloat(tok[3], file, reader.line)};
      if (key == "v") {
        if (n == 5) parseFloat(tok[4], file, reader.line);  // w is checked, then dropped
        mesh.positions.push_back(p);
        vertex_normal.push_back(-1);
      } else {
        file_normals.push_back(p);
      }
    } else if (key == "f") {
      if (n < 4)
        throw FormatError::atLine(file, reader.line, "a face with at least 3 corners",
                                  std::to_string(n - 1) + " corners");
      if (n == kMaxTokens)
        throw FormatError::atLine(file, reader.line,
                                  "a face with fewer than " + std::to_string(kMaxTokens) + " corners",
                                  "more");
      corners.clear();
      for (std::size_t i = 1; i < n; ++i) {
        const std::string_view c = tok[i];
        const std::size_t s1 = c.find('/');
        const long v = parseIndex(c.substr(0, s1), mesh.positions.size(), "vertex", file,
                                  reader.line);
        long vn = -1;
        if (s1 != std::string_view::npos) {
          const std::size_t s2 = c.find('/', s1 + 1);
          if (s2 != std::string_view::npos) {
            if (c.find('/', s2 + 1) != std::string_view::npos)
              throw FormatError::atLine(file, reader.line, "a corner v, v/t, v/t/n or v//n",
                                        shown(c));
            vn = parseIndex(c.substr(s2 + 1), file_normals.size(), "normal", file, reader.line);
          }
        }
        corners.push_back({v, vn});
      }
      for (const auto& [v, vn] : corners)
        if (vn >= 0) vertex_normal[v] = vn;
      for (std::size_t i = 1; i + 1 < corners.size(); ++i)
        mesh.triangles.push_back({static_cast<std::uint32_t>(corners[0][0]),
                                  static_cast<std::uint32_t>(corners[i][0]),
                                  static_cast<std::uint32_t>(corners[i + 1][0])});
    } else if (key == "vt" || key == "vp" || key == "o" || key == "g" || key == "s" ||
               key == "usemtl" || key == "mtllib" || key == "l" || key == "p") {
      continue;
    } else {
      throw FormatError::atLine(file, reader.line,
                                "an OBJ statement (v, vn, vt, f, o, g, s, usemtl, mtllib, l, #)",
                                shown(key));
    }
  }
  bool all = !mesh.positions.empty();
  for (long vn : vertex_normal) all = all && vn >= 0;
  if (all) {
    mesh.normals.reserve(mesh.positions.size());
    for (long vn : vertex_normal) mesh.normals.push_back(file_normals[vn]);
  }
  return mesh;
}

static void appendFloat(std::string& out, float v) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, p);
}

std::string writeObj(const Mesh& mesh) {
  std::string out = "# emalive mesh\n";
  const bool normals = !mesh.normals.empty() && mesh.normals.size() == mesh.positions.size();
  for (const auto& p : mesh.positions) {
    out += "v ";
    appendFloat(out, p[0]);
    out += ' ';
    appendFloat(out, p[1]);
    out += ' ';
    appendFloat(out, p[2]);
    out += '\n';
  }
  if (normals)
    for (const auto& p : mesh.normals) {
      out += "vn ";
      appendFloat(out, p[0]);
      out += ' ';
      appendFloat(out, p[1]);
      out += ' ';
      appendFloat(out, p[2]);
      out += '\n';
    }
  for (const auto& t : mesh.triangles) {
    out += 'f';
    for (std::uint32_t i : t) {
      const std::string s = std::to_string(i + 1);
      out += ' ';
      out += s;
      if (normals) out += "//" + s;
    }
    out += '\n';
  }
  return out;
}

}  // namespace emalive::protocol
