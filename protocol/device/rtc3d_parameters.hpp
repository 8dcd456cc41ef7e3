#pragma once
// The RTC3D parameters document, the XML a server sends (packet type 2) in answer to
// `SendParameters All`:
//   <RT_Parameters Ver='1.00'>
//     <General><Server><Name>...</Name><Ver>...</Ver></Server><Port>3030</Port>...</General>
//     <The_3D><Frequency/><Unit>mm</Unit><Markers>...</Markers></The_3D>
//     <The_6D><Frequency>250.00</Frequency>
//       <Tools><Tool id="1"><Label>TT</Label></Tool>...</Tools></The_6D>
//   </RT_Parameters>
// (the shape of ematoblender's parameter_skeleton.xml; the Wave's own document has not been
// seen). Reading is tolerant: element names match case-insensitively, unknown elements and
// stray text are ignored, a missing or non-numeric frequency is simply absent, Port is taken
// from General or General/Server. What is not XML, or whose root is not RT_Parameters, is a
// FormatError.
// Pure code: no I/O.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace emalive::protocol::rtc3d {

struct Parameters {
  std::string server_name;                // General/Server/Name
  std::string server_version;             // General/Server/Ver
  int port = 0;                           // General/Port (0: absent)
  std::optional<double> frequency_hz;     // The_6D/Frequency, when present and a positive number
  std::vector<std::string> tool_labels;   // The_6D/Tools/Tool/Label, trimmed, in document order
  std::vector<std::string> tool_ids;      // the Tool elements' id attributes (empty when absent)
};

// The document for these parameters (tool ids "1".."N" where tool_ids does not give them).
std::string makeParametersXml(const Parameters& parameters);

// Reads a parameters document. Throws FormatError (malformed XML, wrong root).
Parameters parseParametersXml(std::string_view xml);

}  // namespace emalive::protocol::rtc3d
