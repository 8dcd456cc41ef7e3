#include "protocol/device/rtc3d_parameters.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "protocol/device/rtc3d_xml.hpp"
#include "protocol/format_error.hpp"

namespace emalive::protocol::rtc3d {
namespace {

constexpr const char* kWhat = "RTC3D parameters XML";

std::string frequencyText(double hz) {
  char b[48];
  std::snprintf(b, sizeof b, "%.2f", hz);
  return b;
}

std::optional<double> positiveNumber(std::string_view text) {
  const std::string t(trimXmlSpace(text));
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v) || v <= 0) return std::nullopt;
  return v;
}

std::optional<int> portNumber(const XmlElement* e) {
  if (!e) return std::nullopt;
  const std::string t(trimXmlSpace(e->text));
  if (t.empty() || t.size() > 5 || t.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const int p = std::atoi(t.c_str());
  return p <= 65535 ? std::optional<int>(p) : std::nullopt;
}

}  // namespace

std::string makeParametersXml(const Parameters& p) {
  std::string x = "<RT_Parameters Ver='1.00'>";
  x += "<General><Server><Name>" + escapeXml(p.server_name) + "</Name><Ver>" + escapeXml(p.server_version) + "</Ver></Server>";
  x += "<Port>" + std::to_string(p.port) + "</Port></General>";
  x += "<The_3D><Frequency/><Unit>mm</Unit><Markers/></The_3D>";
  x += "<The_6D>";
  x += p.frequency_hz ? "<Frequency>" + frequencyText(*p.frequency_hz) + "</Frequency>" : std::string("<Frequency/>");
  x += "<Tools>";
  for (std::size_t i = 0; i < p.tool_labels.size(); ++i) {
    const std::string id = i < p.tool_ids.size() && !p.tool_ids[i].empty() ? p.tool_ids[i] : std::to_string(i + 1);
    x += "<Tool id=\"" + escapeXml(id) + "\"><Label>" + escapeXml(p.tool_labels[i]) + "</Label></Tool>";
  }
  x += "</Tools></The_6D></RT_Parameters>";
  return x;
}

Parameters parseParametersXml(std::string_view xml) {
  const XmlElement root = parseXml(xml, kWhat);
  if (!equalsIgnoreCase(root.name, "RT_Parameters"))
    throw FormatError::inFile(kWhat, "the root element <RT_Parameters>", "<" + root.name + ">");
  Parameters p;
  if (const XmlElement* general = root.child("General")) {
    const XmlElement* server = general->child("Server");
    if (server) {
      if (const XmlElement* name = server->child("Name")) p.server_name = std::string(trimXmlSpace(name->text));
      if (const XmlElement* ver = server->child("Ver")) p.server_version = std::string(trimXmlSpace(ver->text));
    }
    std::optional<int> port = portNumber(general->child("Port"));
    if (!port && server) port = portNumber(server->child("Port"));
    if (port) p.port = *port;
  }
  if (const XmlElement* six = root.child("The_6D")) {
    if (const XmlElement* f = six->child("Frequency")) p.frequency_hz = positiveNumber(f->text);
    // Tools under <Tools>, or (tolerated) directly under <The_6D>.
    const XmlElement* tools = six->child("Tools");
    const XmlElement& holder = tools ? *tools : *six;
    for (const XmlElement& t : holder.children) {
      if (!equalsIgnoreCase(t.name, "Tool")) continue;
      const XmlElement* label = t.child("Label");
      p.tool_labels.emplace_back(label ? trimXmlSpace(label->text) : std::string_view());
      const std::string* id = t.attribute("id");
      p.tool_ids.emplace_back(id ? trimXmlSpace(*id) : std::string_view());
    }
  }
  return p;
}

}  // namespace emalive::protocol::rtc3d
