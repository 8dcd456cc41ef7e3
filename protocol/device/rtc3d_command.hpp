#pragma once
// RTC3D command strings (packet type 1, client to server): a command word and space-separated
// parameters, case-insensitive (ematoblender's emulator lower-cases them; NDI's sample client
// mixes cases). What the client sends and what the simulated device parses:
//   Version 1.0
//   SetByteOrder BigEndian|LittleEndian
//   SendParameters All|General|3D|6D|Analog|Force|Events ...
//   StreamFrames AllFrames|Frequency:n|FrequencyDivisor:n [3D] [6D] [Analog] [Force] [Events] [All]
//   StreamFrames Stop
//   SendCurrentFrame [components]
//   Bye
// Pure code: no I/O.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/device/rtc3d_bytes.hpp"

namespace emalive::protocol::rtc3d {

struct Command {
  std::string name;               // lower-case command word ("" for an empty command)
  std::vector<std::string> args;  // as sent
  bool is(std::string_view lower_name) const { return name == lower_name; }
};

// Splits a command's text at ASCII whitespace (trailing NULs and spaces ignored).
Command parseCommand(std::string_view text);

enum class StreamMode { AllFrames, Frequency, FrequencyDivisor, Stop };

struct StreamRequest {
  StreamMode mode = StreamMode::AllFrames;
  double value = 0;        // Frequency:n (Hz) or FrequencyDivisor:n
  bool wants_6d = true;    // 6D or All named, or no component named at all (every component)
  std::string error;       // non-empty: the request is malformed (said why)
};

// The parameters of a StreamFrames command.
StreamRequest parseStreamFrames(const Command& command);

// `StreamFrames AllFrames 6D`, or `StreamFrames Frequency:n 6D` for frequency_hz > 0 (n as an
// integer when it is one).
std::string streamFramesCommand(double frequency_hz);

// `SetByteOrder BigEndian|LittleEndian`.
std::string setByteOrderCommand(ByteOrder order);

// The byte order a SetByteOrder command names; nullopt when it names none.
std::optional<ByteOrder> parseByteOrder(const Command& command);

}  // namespace emalive::protocol::rtc3d
