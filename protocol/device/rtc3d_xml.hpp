#pragma once
// A small, careful XML reader for the RTC3D parameters (no XML library in the protocol module):
// elements, attributes in single or double quotes, character data, CDATA, the five predefined
// entities and numeric character references (decoded to UTF-8); the prolog, comments,
// processing instructions and a DOCTYPE without internal subset are skipped. Namespaces, DTDs
// and encodings other than UTF-8/ASCII are not interpreted. Iterative (no recursion) with a
// nesting limit, so hostile input cannot exhaust the stack. Malformed input — an unclosed or
// mismatched tag, an unknown entity, text outside the root, a second root — is a FormatError
// naming the byte offset; nothing else is ever thrown.
// Pure code: no I/O.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace emalive::protocol::rtc3d {

constexpr int kMaxXmlDepth = 64;

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // decoded values, in order
  std::string text;  // character data directly inside this element, concatenated, decoded
  std::vector<XmlElement> children;

  // First child with this name (ASCII case-insensitive), or nullptr.
  const XmlElement* child(std::string_view child_name) const;
  // Value of the attribute with this name (case-insensitive), or nullptr.
  const std::string* attribute(std::string_view attribute_name) const;
};

// Parses a whole document and returns its root element. `what` names the input in errors.
XmlElement parseXml(std::string_view text, const std::string& what = "RTC3D parameters XML");

// Text with & < > " ' replaced by entities (for element text and attribute values).
std::string escapeXml(std::string_view text);

// ASCII case-insensitive equality (element names of devices are not consistently cased).
bool equalsIgnoreCase(std::string_view a, std::string_view b);

// Without leading and trailing ASCII whitespace.
std::string_view trimXmlSpace(std::string_view s);

}  // namespace emalive::protocol::rtc3d
