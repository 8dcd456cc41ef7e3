#include "protocol/device/rtc3d_xml.hpp"

#include <cstdint>

#include "protocol/format_error.hpp"

namespace emalive::protocol::rtc3d {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

bool isNameStart(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || u >= 0x80;
}

bool isNameChar(char c) { return isNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::string quoted(std::string_view s) {
  std::string q = "'";
  for (char c : s.substr(0, 40)) q.push_back(static_cast<unsigned char>(c) < 0x20 ? '?' : c);
  if (s.size() > 40) q += "...";
  return q + "'";
}

class Scanner {
 public:
  Scanner(std::string_view text, const std::string& what) : s_(text), what_(what) {}

  XmlElement run() {
    std::vector<XmlElement> open;
    bool have_root = false;
    XmlElement root;
    while (pos_ < s_.size()) {
      if (s_[pos_] != '<') {
        const std::size_t start = pos_;
        std::string text = readText();
        if (open.empty()) {
          for (char c : text)
            if (!isSpace(c) && c != '\0')
              fail(start, have_root ? "nothing but markup after the root element" : "the root element", "text " + quoted(text));
        } else {
          open.back().text += text;
        }
        continue;
      }
      if (startsWith("<?")) {
        skipPast("?>", "the end '?>' of a processing instruction");
      } else if (startsWith("<!--")) {
        skipPast("-->", "the end '-->' of a comment");
      } else if (startsWith("<![CDATA[")) {
        const std::size_t start = pos_;
        if (open.empty()) fail(start, "CDATA inside an element", "CDATA outside the root element");
        pos_ += 9;
        const std::size_t end = s_.find("]]>", pos_);
        if (end == std::string_view::npos) fail(start, "the end ']]>' of a CDATA section", "the end of the document");
        open.back().text.append(s_.substr(pos_, end - pos_));
        pos_ = end + 3;
      } else if (startsWith("<!")) {
        const std::size_t start = pos_;
        if (have_root || !open.empty()) fail(start, "a declaration before the root element only", quoted(s_.substr(pos_)));
        const std::size_t end = s_.find('>', pos_);
        if (end == std::string_view::npos) fail(start, "the end '>' of a declaration", "the end of the document");
        if (s_.substr(pos_, end - pos_).find('[') != std::string_view::npos)
          fail(start, "a DOCTYPE without internal subset", quoted(s_.substr(pos_, end - pos_)));
        pos_ = end + 1;
      } else if (startsWith("</")) {
        const std::size_t start = pos_;
        pos_ += 2;
        const std::string name = readName("an element name after '</'");
        skipSpace();
        expect('>', "'>' closing the end tag </" + name);
        if (open.empty()) fail(start, "no end tag outside the root element", "</" + name + ">");
        if (open.back().name != name) fail(start, "</" + open.back().name + ">", "</" + name + ">");
        XmlElement done = std::move(open.back());
        open.pop_back();
        if (open.empty()) {
          root = std::move(done);
          have_root = true;
        } else {
          open.back().children.push_back(std::move(done));
        }
      } else {
        const std::size_t start = pos_;
        if (open.empty() && have_root) fail(start, "one root element", "a second element " + quoted(s_.substr(pos_)));
        if (static_cast<int>(open.size()) >= kMaxXmlDepth)
          fail(start, "elements nested at most " + std::to_string(kMaxXmlDepth) + " deep", "a deeper element");
        ++pos_;
        XmlElement e;
        e.name = readName("an element name after '<'");
        bool empty = false;
        for (;;) {
          const bool had_space = skipSpace();
          if (pos_ >= s_.size()) fail(pos_, "'>' closing the start tag <" + e.name, "the end of the document");
          if (s_[pos_] == '>') {
            ++pos_;
            break;
          }
          if (startsWith("/>")) {
            pos_ += 2;
            empty = true;
            break;
          }
          if (!had_space) fail(pos_, "a space, '>' or '/>' in the start tag <" + e.name, quoted(s_.substr(pos_)));
          std::string attr = readName("an attribute name in <" + e.name);
          skipSpace();
          expect('=', "'=' after the attribute " + attr);
          skipSpace();
          if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\''))
            fail(pos_, "a quoted value of the attribute " + attr, pos_ >= s_.size() ? "the end of the document" : quoted(s_.substr(pos_)));
          const char q = s_[pos_++];
          std::string value;
          for (;;) {
            if (pos_ >= s_.size()) fail(pos_, "the closing quote of the attribute " + attr, "the end of the document");
            const char c = s_[pos_];
            if (c == q) {
              ++pos_;
              break;
            }
            if (c == '<') fail(pos_, "no '<' in the value of the attribute " + attr, "'<'");
            if (c == '&') {
              readEntity(value);
            } else {
              value.push_back(c);
              ++pos_;
            }
          }
          for (const auto& a : e.attributes)
            if (a.first == attr) fail(pos_, "each attribute once in <" + e.name, "a second " + attr);
          e.attributes.emplace_back(std::move(attr), std::move(value));
        }
        if (empty) {
          if (open.empty()) {
            root = std::move(e);
            have_root = true;
          } else {
            open.back().children.push_back(std::move(e));
          }
        } else {
          open.push_back(std::move(e));
        }
      }
    }
    if (!open.empty()) fail(pos_, "</" + open.back().name + ">", "the end of the document");
    if (!have_root) fail(pos_, "a root element", "the end of the document");
    return root;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& expected, const std::string& found) const {
    throw FormatError::atOffset(what_, at, expected, found);
  }

  bool startsWith(std::string_view p) const { return s_.substr(pos_, p.size()) == p; }

  bool skipSpace() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && isSpace(s_[pos_])) ++pos_;
    return pos_ > start;
  }

  void skipPast(std::string_view end, const std::string& expected) {
    const std::size_t at = s_.find(end, pos_ + 2);
    if (at == std::string_view::npos) fail(pos_, expected, "the end of the document");
    pos_ = at + end.size();
  }

  void expect(char c, const std::string& expected) {
    if (pos_ >= s_.size() || s_[pos_] != c) fail(pos_, expected, pos_ >= s_.size() ? "the end of the document" : quoted(s_.substr(pos_)));
    ++pos_;
  }

  std::string readName(const std::string& expected) {
    if (pos_ >= s_.size() || !isNameStart(s_[pos_]))
      fail(pos_, expected, pos_ >= s_.size() ? "the end of the document" : quoted(s_.substr(pos_)));
    const std::size_t start = pos_;
    while (pos_ < s_.size() && isNameChar(s_[pos_])) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }

  std::string readText() {
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != '<') {
      if (s_[pos_] == '&') {
        readEntity(out);
      } else {
        out.push_back(s_[pos_]);
        ++pos_;
      }
    }
    return out;
  }

  // At '&': appends the decoded entity and moves past its ';'.
  void readEntity(std::string& out) {
    const std::size_t start = pos_;
    const std::size_t semi = s_.find(';', pos_);
    if (semi == std::string_view::npos || semi - pos_ > 12)
      fail(start, "an entity ending in ';' (&amp; &lt; &gt; &quot; &apos; &#N; &#xH;)", quoted(s_.substr(pos_, 12)));
    const std::string_view ent = s_.substr(pos_ + 1, semi - pos_ - 1);
    pos_ = semi + 1;
    if (ent == "amp") return out.push_back('&');
    if (ent == "lt") return out.push_back('<');
    if (ent == "gt") return out.push_back('>');
    if (ent == "quot") return out.push_back('"');
    if (ent == "apos") return out.push_back('\'');
    if (ent.size() >= 2 && ent[0] == '#') {
      const bool hex = ent[1] == 'x' || ent[1] == 'X';
      const std::string_view digits = ent.substr(hex ? 2 : 1);
      std::uint32_t cp = 0;
      bool ok = !digits.empty();
      for (char c : digits) {
        int d;
        if (c >= '0' && c <= '9') d = c - '0';
        else if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
        else if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
        else { ok = false; break; }
        cp = cp * (hex ? 16 : 10) + static_cast<std::uint32_t>(d);
        if (cp > 0x10FFFF) { ok = false; break; }
      }
      if (ok && cp != 0 && !(cp >= 0xD800 && cp <= 0xDFFF)) return appendUtf8(out, cp);
      fail(start, "a character reference to a Unicode character", "&" + std::string(ent) + ";");
    }
    fail(start, "a known entity (&amp; &lt; &gt; &quot; &apos; &#N; &#xH;)", "&" + std::string(ent) + ";");
  }

  std::string_view s_;
  const std::string& what_;
  std::size_t pos_ = 0;
};

}  // namespace

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string_view trimXmlSpace(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const XmlElement& c : children)
    if (equalsIgnoreCase(c.name, child_name)) return &c;
  return nullptr;
}

const std::string* XmlElement::attribute(std::string_view attribute_name) const {
  for (const auto& a : attributes)
    if (equalsIgnoreCase(a.first, attribute_name)) return &a.second;
  return nullptr;
}

XmlElement parseXml(std::string_view text, const std::string& what) { return Scanner(text, what).run(); }

std::string escapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out.push_back(c);
    }
  }
  return out;
}

}  // namespace emalive::protocol::rtc3d
