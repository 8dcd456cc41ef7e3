#include "protocol/mesh/ply_mesh.hpp"

#include "protocol/format_error.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>

namespace emalive::protocol {

namespace {

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Scalar> scalarFromName(std::string_view n) {
  if (n == "char" || n == "int8") return Scalar::Int8;
  if (n == "uchar" || n == "uint8") return Scalar::UInt8;
  if (n == "short" || n == "int16") return Scalar::Int16;
  if (n == "ushort" || n == "uint16") return Scalar::UInt16;
  if (n == "int" || n == "int32") return Scalar::Int32;
  if (n == "uint" || n == "uint32") return Scalar::UInt32;
  if (n == "float" || n == "float32") return Scalar::Float32;
  if (n == "double" || n == "float64") return Scalar::Float64;
  return std::nullopt;
}

std::size_t scalarSize(Scalar s) {
  switch (s) {
    case Scalar::Int8: case Scalar::UInt8: return 1;
    case Scalar::Int16: case Scalar::UInt16: return 2;
    case Scalar::Int32: case Scalar::UInt32: case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
  }
  return 1;
}

bool isInteger(Scalar s) { return s != Scalar::Float32 && s != Scalar::Float64; }

struct Property {
  std::string name;
  Scalar type = Scalar::Float32;
  bool list = false;
  Scalar count_type = Scalar::UInt8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  std::uint64_t line = 0;
};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// A value for an error message (integers as such; huge or fractional ones in %g form).
std::string numberText(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isBlank(s[i])) ++i;
    if (i >= s.size()) break;
    std::size_t j = i;
    while (j < s.size() && !isBlank(s[j])) ++j;
    out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string shown(std::string_view s) {
  std::string r(s.substr(0, 40));
  for (char& c : r)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  if (s.size() > 40) r += "...";
  return "'" + r + "'";
}

// Reads the body values of one element instance, either from ASCII tokens or binary bytes.
class BodyReader {
 public:
  BodyReader(std::string_view bytes, std::size_t pos, PlyEncoding enc, std::uint64_t line,
             const std::string& file)
      : bytes_(bytes), pos_(pos), enc_(enc), line_(line), file_(file) {}

  // Starts an element instance (ASCII: the next non-empty line).
  void beginInstance() {
    if (enc_ != PlyEncoding::Ascii) return;
    while (true) {
      if (pos_ >= bytes_.size())
        throw FormatError::atLine(file_, line_ + 1, "another element line", "end of file");
      std::size_t end = bytes_.find('\n', pos_);
      if (end == std::string_view::npos) end = bytes_.size();
      std::string_view l = bytes_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_;
      tokens_ = split(l);
      next_ = 0;
      if (!tokens_.empty()) return;
    }
  }
  void endInstance() {
    if (enc_ == PlyEncoding::Ascii && next_ != tokens_.size())
      throw FormatError::atLine(file_, line_,
                                std::to_string(next_) + " values for this element",
                                std::to_string(tokens_.size()) + " values");
  }

  double read(Scalar type) {
    if (enc_ == PlyEncoding::Ascii) {
      if (next_ >= tokens_.size())
        throw FormatError::atLine(file_, line_, "more values on this element line",
                                  std::to_string(tokens_.size()) + " values");
      const std::string_view t = tokens_[next_++];
      double v = 0.0;
      const char* b = t.data();
      if (*b == '+') ++b;
      auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
      if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
        throw FormatError::atLine(file_, line_, "a number", shown(t));
      if (isInteger(type) && v != std::floor(v))
        throw FormatError::atLine(file_, line_, "an integer", shown(t));
      return v;
    }
    const std::size_t n = scalarSize(type);
    if (bytes_.size() - pos_ < n || pos_ > bytes_.size())
      throw FormatError::atOffset(file_, pos_, std::to_string(n) + " more bytes", "end of file");
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, n);
    const bool little = enc_ == PlyEncoding::BinaryLittleEndian;
    std::uint64_t u = 0;
    for (std::size_t i = 0; i < n; ++i) u |= std::uint64_t(b[little ? i : n - 1 - i]) << (8 * i);
    offset_of_last_ = pos_;
    pos_ += n;
    switch (type) {
      case Scalar::Int8: return static_cast<std::int8_t>(u);
      case Scalar::UInt8: return static_cast<std::uint8_t>(u);
      case Scalar::Int16: return static_cast<std::int16_t>(u);
      case Scalar::UInt16: return static_cast<std::uint16_t>(u);
      case Scalar::Int32: return static_cast<std::int32_t>(u);
      case Scalar::UInt32: return static_cast<std::uint32_t>(u);
      case Scalar::Float32: {
        const auto u32 = static_cast<std::uint32_t>(u);
        float f;
        std::memcpy(&f, &u32, 4);
        return f;
      }
      case Scalar::Float64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0.0;
  }

  // Raises an error about the value just read.
  [[noreturn]] void fail(const std::string& expected, const std::string& found) const {
    if (enc_ == PlyEncoding::Ascii) throw FormatError::atLine(file_, line_, expected, found);
    throw FormatError::atOffset(file_, offset_of_last_, expected, found);
  }
  std::size_t remaining() const { return pos_ <= bytes_.size() ? bytes_.size() - pos_ : 0; }
  // Whether `count` more values of `type` can follow (bounds list lengths before reading them).
  bool canHold(double count, Scalar type) const {
    if (count < 0) return false;
    if (enc_ == PlyEncoding::Ascii) return count <= double(tokens_.size() - next_);
    return count * double(scalarSize(type)) <= double(remaining());
  }
  std::size_t position() const { return pos_; }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  PlyEncoding enc_;
  std::uint64_t line_;
  const std::string& file_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 0;
  std::size_t offset_of_last_ = 0;
};

// The header: the encoding, the elements with their properties, where the body starts.
struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
  std::uint64_t lines = 0;  // header lines, for the body's line numbers
};

// One header line's "property ..." declaration.
Property parseProperty(const std::vector<std::string_view>& t, std::string_view l, std::uint64_t line,
                       const std::string& file) {
  if (t.size() == 5 && t[1] == "list") {
    auto ct = scalarFromName(t[2]);
    auto it = scalarFromName(t[3]);
    if (!ct || !it || !isInteger(*ct))
      throw FormatError::atLine(file, line, "property list <integer count type> <type> <name>", shown(l));
    return {std::string(t[4]), *it, true, *ct};
  }
  if (t.size() == 3) {
    auto ty = scalarFromName(t[1]);
    if (!ty) throw FormatError::atLine(file, line, "a PLY scalar type", shown(t[1]));
    return {std::string(t[2]), *ty, false, Scalar::UInt8};
  }
  throw FormatError::atLine(file, line, "property <type> <name>", shown(l));
}

PlyHeader readHeader(std::string_view bytes, const std::string& file) {
  PlyHeader h;
  std::size_t pos = 0;
  std::uint64_t line = 0;
  std::optional<PlyEncoding> enc;
  bool ended = false;
  while (!ended) {
    if (pos >= bytes.size())
      throw FormatError::atLine(file, line + 1, "a header line ('end_header')", "end of file");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos)
      throw FormatError::atLine(file, line + 1, "a header line ending in a newline", "end of file");
    std::string_view l = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (l.size() > 4096)
      throw FormatError::atLine(file, line, "a header line of at most 4096 bytes", std::to_string(l.size()) + " bytes");
    const std::vector<std::string_view> t = split(l);
    if (line == 1) {
      if (t.size() != 1 || t[0] != "ply") throw FormatError::atLine(file, line, "'ply'", shown(l));
      continue;
    }
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 || t[2] != "1.0") throw FormatError::atLine(file, line, "format <encoding> 1.0", shown(l));
      if (t[1] == "ascii") enc = PlyEncoding::Ascii;
      else if (t[1] == "binary_little_endian") enc = PlyEncoding::BinaryLittleEndian;
      else if (t[1] == "binary_big_endian") enc = PlyEncoding::BinaryBigEndian;
      else throw FormatError::atLine(file, line, "ascii, binary_little_endian or binary_big_endian", shown(t[1]));
    } else if (t[0] == "element") {
      std::uint64_t count = 0;
      if (t.size() != 3) throw FormatError::atLine(file, line, "element <name> <count>", shown(l));
      auto [p, ec] = std::from_chars(t[2].data(), t[2].data() + t[2].size(), count);
      if (ec != std::errc() || p != t[2].data() + t[2].size())
        throw FormatError::atLine(file, line, "element <name> <count>", shown(l));
      h.elements.push_back({std::string(t[1]), count, {}, line});
    } else if (t[0] == "property") {
      if (h.elements.empty()) throw FormatError::atLine(file, line, "'element' before 'property'", shown(l));
      h.elements.back().props.push_back(parseProperty(t, l, line, file));
    } else if (t[0] == "end_header") {
      ended = true;
    } else {
      throw FormatError::atLine(file, line, "a PLY header keyword", shown(t[0]));
    }
  }
  if (!enc) throw FormatError::atLine(file, line, "a 'format' line before end_header", "none");
  h.encoding = *enc;
  h.body_offset = pos;
  h.lines = line;
  return h;
}

// Which properties of an element the mesh takes: x y z (nx ny nz) of "vertex", the index list of
// "face"; -1 where absent. Other elements and properties are read and skipped.
struct ElementRoles {
  std::array<int, 6> vertex{-1, -1, -1, -1, -1, -1};  // x, y, z, nx, ny, nz
  int face = -1;
  bool hasNormals() const { return vertex[3] >= 0 && vertex[4] >= 0 && vertex[5] >= 0; }
};

ElementRoles rolesOf(const Element& e, const std::string& file) {
  static const char* const kVertexNames[6] = {"x", "y", "z", "nx", "ny", "nz"};
  ElementRoles r;
  for (std::size_t k = 0; k < e.props.size(); ++k) {
    const Property& p = e.props[k];
    const int kk = static_cast<int>(k);
    if (e.name == "vertex" && !p.list)
      for (int a = 0; a < 6; ++a)
        if (p.name == kVertexNames[a]) r.vertex[static_cast<std::size_t>(a)] = kk;
    if (e.name == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
      if (!isInteger(p.type)) throw FormatError::atLine(file, e.line, "integer face indices", "floating point");
      r.face = kk;
    }
  }
  return r;
}

// Reads every instance of element e into the mesh (vertices and normals of "vertex", triangles
// fanned from the polygons of "face"). vertex_count: of the vertex element read so far, if any.
void readElement(BodyReader& body, const Element& e, const ElementRoles& roles, std::optional<std::uint64_t> vertex_count,
                 Mesh& mesh) {
  const bool is_vertex = e.name == "vertex";
  const bool normals = is_vertex && roles.hasNormals();
  std::vector<std::uint32_t> poly;
  for (std::uint64_t i = 0; i < e.count; ++i) {
    body.beginInstance();
    std::array<double, 6> v{};
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      const int kk = static_cast<int>(k);
      if (!p.list) {
        const double x = body.read(p.type);
        for (std::size_t a = 0; a < 6; ++a)
          if (kk == roles.vertex[a]) v[a] = x;
        continue;
      }
      const double c = body.read(p.count_type);
      if (kk == roles.face && c < 3) body.fail("a face with at least 3 vertices", numberText(c));
      if (!body.canHold(c, p.type)) body.fail("a list length the remaining file can hold", numberText(c));
      const std::size_t count = static_cast<std::size_t>(c);
      poly.clear();
      for (std::size_t j = 0; j < count; ++j) {
        const double x = body.read(p.type);
        if (kk != roles.face) continue;
        if (x < 0 || x >= 4294967295.0 || (vertex_count && x >= double(*vertex_count)))
          body.fail("a vertex index below " + std::to_string(vertex_count.value_or(0)), numberText(x));
        poly.push_back(static_cast<std::uint32_t>(x));
      }
      if (kk == roles.face)
        for (std::size_t j = 1; j + 1 < poly.size(); ++j) mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
    }
    body.endInstance();
    if (is_vertex) {
      for (std::size_t a = 0; a < 6; ++a)
        if ((a < 3 || normals) && (!std::isfinite(v[a]) || std::abs(v[a]) > 3.0e38))
          body.fail("finite vertex coordinates", "a non-finite value");
      mesh.positions.push_back({static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])});
      if (normals) mesh.normals.push_back({static_cast<float>(v[3]), static_cast<float>(v[4]), static_cast<float>(v[5])});
    }
  }
}

}  // namespace

Mesh readPly(std::string_view bytes, const std::string& file) {
  const PlyHeader header = readHeader(bytes, file);
  Mesh mesh;
  BodyReader body(bytes, header.body_offset, header.encoding, header.lines, file);
  std::optional<std::uint64_t> vertex_count;  // set once the vertex element is known
  for (const Element& e : header.elements) {
    // Every instance takes at least one byte: bounds the count before any allocation.
    if (e.count > body.remaining())
      throw FormatError::atLine(file, e.line,
                                "an element count the " + std::to_string(body.remaining()) + " remaining bytes can hold",
                                std::to_string(e.count));
    if (e.props.empty() && e.count > 0)
      throw FormatError::atLine(file, e.line, "at least one property for element " + e.name, "none");
    const ElementRoles roles = rolesOf(e, file);
    if (e.name == "vertex") {
      if (roles.vertex[0] < 0 || roles.vertex[1] < 0 || roles.vertex[2] < 0)
        throw FormatError::atLine(file, e.line, "vertex properties x, y and z", "missing");
      if (vertex_count) throw FormatError::atLine(file, e.line, "one vertex element", "a second one");
      vertex_count = e.count;
      mesh.positions.reserve(e.count);
      if (roles.hasNormals()) mesh.normals.reserve(e.count);
    }
    if (e.name == "face" && roles.face < 0)
      throw FormatError::atLine(file, e.line, "a face list property vertex_indices", "none");
    readElement(body, e, roles, vertex_count, mesh);
  }
  if (!vertex_count) throw FormatError::inFile(file, "a vertex element", "none");
  // Faces declared before the vertices were read without a bound: check them now.
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t i : mesh.triangles[t])
      if (i >= mesh.positions.size())
        throw FormatError::inFile(file, "face vertex indices below " + std::to_string(mesh.positions.size()),
                                  "index " + std::to_string(i) + " in triangle " + std::to_string(t));
  return mesh;
}

namespace {
void putFloat(std::string& out, float f, PlyEncoding enc) {
  if (enc == PlyEncoding::Ascii) {
    char buf[32];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, f);
    out.append(buf, p);
    return;
  }
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) {
    const int shift = enc == PlyEncoding::BinaryLittleEndian ? 8 * i : 8 * (3 - i);
    out.push_back(static_cast<char>((u >> shift) & 0xff));
  }
}
void putInt(std::string& out, std::uint32_t u, PlyEncoding enc) {
  if (enc == PlyEncoding::Ascii) {
    out += std::to_string(u);
    return;
  }
  for (int i = 0; i < 4; ++i) {
    const int shift = enc == PlyEncoding::BinaryLittleEndian ? 8 * i : 8 * (3 - i);
    out.push_back(static_cast<char>((u >> shift) & 0xff));
  }
}
}  // namespace

std::string writePly(const Mesh& mesh, PlyEncoding enc) {
  const bool normals = !mesh.normals.empty() && mesh.normals.size() == mesh.positions.size();
  std::string out = "ply\nformat ";
  out += enc == PlyEncoding::Ascii                ? "ascii"
         : enc == PlyEncoding::BinaryLittleEndian ? "binary_little_endian"
                                                  : "binary_big_endian";
  out += " 1.0\ncomment written by emalive\n";
  out += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  const bool ascii = enc == PlyEncoding::Ascii;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    for (int a = 0; a < 3; ++a) {
      if (ascii && a) out += ' ';
      putFloat(out, mesh.positions[v][a], enc);
    }
    if (normals)
      for (int a = 0; a < 3; ++a) {
        if (ascii) out += ' ';
        putFloat(out, mesh.normals[v][a], enc);
      }
    if (ascii) out += '\n';
  }
  for (const auto& t : mesh.triangles) {
    if (ascii) out += '3';
    else out.push_back(3);
    for (std::uint32_t i : t) {
      if (ascii) out += ' ';
      putInt(out, i, enc);
    }
    if (ascii) out += '\n';
  }
  return out;
}

}  // namespace emalive::protocol
