#pragma once
// Parser of the client → server control messages (docs/protocol.md): subscribe, ping, command,
// targets (a target set, handled as a command: docs/biofeedback.md).
// Pure function of the text; every malformed input yields an error code and a message that
// names the offending field, never an exception.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "protocol/messages/mesh_encoder.hpp"

namespace emalive::protocol {

// The `code` of an `error` message.
enum class ErrorCode { BadJson, BadMessage, UnknownType, Unauthorized, RateLimited, Unavailable };
// "bad_json", "bad_message", "unknown_type", "unauthorized", "rate_limited", "unavailable".
const char* toString(ErrorCode code);

enum class StreamFormat { Binary, Json };

// The range of a subscribe "rate" (docs/protocol.md). Below 0.1 Hz the decimation factor of a
// 400 Hz source would pass 4000 and "1e-300" would overflow it.
inline constexpr double kMinSubscribeRateHz = 0.1;
inline constexpr double kMaxSubscribeRateHz = 10000.0;

struct SubscribeRequest {
  bool coils = false, bvh = false, mesh = false, status = false, palate = false, targets = false;
  bool template_stream = false;  // the "template" stream (the template tongue, docs/biofeedback.md)
  StreamFormat format = StreamFormat::Binary;
  std::optional<double> rate_hz;  // kMinSubscribeRateHz..kMaxSubscribeRateHz when present
  MeshEncoding mesh_encoding = MeshEncoding::Float32;
};

struct PingRequest {
  double t_client = 0.0;  // echoed in the pong
};

enum class CommandName {
  Pause, Resume, Seek, Speed, RecordStart, RecordStop, CaptureBindPose,
  // Biofeedback (docs/biofeedback.md): a `targets` message sets the target set; the others run
  // its sequence.
  SetTargets, TargetsStart, TargetsPause, TargetsResume, TargetsStop,
  // The template tongue: play a recording as a ghost (args file, loop), and stop it.
  TemplateStart, TemplateStop
};
// The wire name ("pause", "record_start", …).
const char* toString(CommandName name);

struct CommandRequest {
  std::string id;      // ≤ 64 characters, echoed in the ack
  CommandName name = CommandName::Pause;
  std::string token;   // empty when absent
  // Arguments, validated per name: seek position_s ≥ 0; speed factor in [0, 100];
  // record_start dir (may be empty: the configured folder); capture_bind_pose samples in
  // [1, 10000] (default 100).
  double position_s = 0.0;
  double factor = 1.0;
  std::string dir;
  int samples = 100;
  // SetTargets: the "set" object as JSON text (checked by the daemon, which names the field
  // in its nack); empty: clear the target set ("set": null).
  std::string target_set_json;
  // TemplateStart: the recording, relative to the configured recording folder; loop (default true).
  std::string file;
  bool loop = true;
};

using ClientMessage = std::variant<SubscribeRequest, PingRequest, CommandRequest>;

struct ParseError {
  ErrorCode code = ErrorCode::BadJson;
  std::string message;  // e.g. "subscribe: 'streams' must be an array of strings"
  std::string id;       // the command id when one could be read (for the failed ack)
};

struct ParseResult {
  std::optional<ClientMessage> message;  // set on success
  ParseError error;                      // meaningful when message is empty
};

ParseResult parseClientMessage(std::string_view text);

}  // namespace emalive::protocol
