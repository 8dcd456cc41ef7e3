#pragma once
// The four reply layouts of the Carstens cs5recorder `data` command (../shared/spec/devices.md
// §1). The reply has no header: its size alone says which layout it is, so the size is the one
// thing a client can check, and it must be one of these four:
//
//   layout     model  N   T  head block  bytes   rate
//   ag500      AG500  12  6  no           960    200 Hz
//   ag501-12   AG501  12  9  no          1248    250 Hz
//   ag501-16   AG501  16  9  no          1648    250 Hz
//   ag501-24   AG501  24  9  yes         3120    250 Hz
//
// size = 4 + 4 + 8 N T + 40 + 28 N (+ 28 N with the head block). The rates are the devices'
// defaults (configurable on the device; the reply does not carry them).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace emalive::protocol {

enum class Cs5Layout : std::uint8_t { Ag500, Ag501x12, Ag501x16, Ag501x24 };

struct Cs5LayoutInfo {
  Cs5Layout layout;
  const char* name;   // "ag500", "ag501-12", "ag501-16", "ag501-24" (fake-device --layout)
  const char* model;  // "AG500" or "AG501"
  int sensors;        // N
  int transmitters;   // T
  bool head_block;    // the 24-channel layout's head-corrected poses after pos[]
  std::size_t reply_bytes;
  double nominal_rate_hz;
};

constexpr int kCs5Layouts = 4;
constexpr std::size_t kCs5SmallestReplyBytes = 960;
constexpr std::size_t kCs5LargestReplyBytes = 3120;

// Byte offsets of the fields (little-endian, arrays sensor-major).
constexpr std::size_t kCs5CounterOffset = 0;      // u32: bit 31 recording, bits 0-30 counter
constexpr std::size_t kCs5SweepOffset = 4;        // u32 sweep number
constexpr std::size_t kCs5DataSOffset = 8;        // f32 dataS[N][T]
constexpr std::size_t kCs5ExtraWords = 10;        // u32 extra[10] after dataC
constexpr std::uint32_t kCs5RecordingBit = 0x80000000u;
constexpr std::uint32_t kCs5CounterMask = 0x7FFFFFFFu;
constexpr std::size_t cs5DataCOffset(int n, int t) { return 8 + 4 * std::size_t(n) * std::size_t(t); }
constexpr std::size_t cs5ExtraOffset(int n, int t) { return 8 + 8 * std::size_t(n) * std::size_t(t); }
constexpr std::size_t cs5PosOffset(int n, int t) { return 48 + 8 * std::size_t(n) * std::size_t(t); }
constexpr std::size_t cs5HeadOffset(int n, int t) { return cs5PosOffset(n, t) + 28 * std::size_t(n); }
constexpr std::size_t cs5ReplyBytes(int n, int t, bool head) {
  return cs5HeadOffset(n, t) + (head ? 28 * std::size_t(n) : 0);
}
static_assert(cs5ReplyBytes(12, 6, false) == 960 && cs5ReplyBytes(12, 9, false) == 1248 &&
                  cs5ReplyBytes(16, 9, false) == 1648 && cs5ReplyBytes(24, 9, true) == 3120,
              "the four sizes of the spec");

const Cs5LayoutInfo& cs5LayoutInfo(Cs5Layout layout);
// Index 0..3 in the table above.
const Cs5LayoutInfo& cs5LayoutAt(int index);

// The layout of a reply of this many bytes; nullopt for any other size.
std::optional<Cs5Layout> cs5LayoutForSize(std::size_t bytes);
// The same, throwing FormatError naming the size found and the four valid ones.
Cs5Layout cs5LayoutFromSize(std::size_t bytes);
// By name ("ag500", "ag501-12", "ag501-16", "ag501-24"); nullopt otherwise.
std::optional<Cs5Layout> cs5LayoutByName(std::string_view name);
// "AG500 12 sensors x 6 transmitters (960-byte replies)", "AG501 16 channels (1648-byte replies)".
std::string cs5LayoutDescription(Cs5Layout layout);
// "960 (AG500), 1248 (AG501 12 channels), 1648 (AG501 16 channels) or 3120 bytes (AG501 24 channels)".
std::string cs5ValidSizesText();

}  // namespace emalive::protocol
