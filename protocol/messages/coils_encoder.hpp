#pragma once
// Encoders of the `coils` stream (docs/protocol.md): the JSON text message and the binary
// kind-1 message. A frame is encoded once for all clients; the hub then patches t_sent into
// each client's copy at send time (patchCoilsJsonTimeSent / patchBinaryTimeSent), which is why
// the JSON t_sent value is written at a fixed width.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/messages/frame_messages.hpp"

namespace emalive::protocol {

struct CoilsJson {
  std::string text;
  std::size_t t_sent_offset = 0;  // where the fixed-width t_sent value starts in text
};

// {"type":"coils","seq":…,"t_device":…,"t_received":…,"t_processed":…,"t_sent":…,
//  "sensors":[{"name":…,"pos":[x,y,z],"axis":[…],"rms":…,"status":"ok"},…]}
// names[i] names frame.sensors[i] (missing names become "S<i+1>"). pos/axis are null unless
// the status is ok or recovered. Non-finite numbers become null (JSON has no NaN).
CoilsJson encodeCoilsJson(const CoilFrame& frame, const std::vector<std::string>& names);
// Overwrites t_sent in place (keeps the message length).
void patchCoilsJsonTimeSent(CoilsJson& message, double t_sent_s);

// Binary kind 1: 48-byte header, u16 count, u16 0, count × 32-byte records.
std::string encodeCoilsBinary(const CoilFrame& frame);
// The inverse, for clients and tests; nullopt when the message is not a well-formed kind-1
// message (wrong length, kind, version, count or status byte).
std::optional<CoilFrame> decodeCoilsBinary(std::string_view message);

// Appends the shortest decimal form of a finite value, or "null".
void appendJsonNumber(std::string& out, double value);
void appendJsonNumber(std::string& out, float value);
// Appends a JSON string literal with the escapes JSON requires.
void appendJsonString(std::string& out, std::string_view text);

}  // namespace emalive::protocol
