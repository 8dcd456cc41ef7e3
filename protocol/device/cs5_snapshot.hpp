#pragma once
// The binary reply of the cs5recorder `data` command: one snapshot of the device's latest sample
// (../shared/spec/devices.md §1; layouts in cs5_layout.hpp). Pure code: decode, encode (the
// fake device's side, a byte-exact inverse) and the conversion to a protocol::Frame.
//
// What is verified from public client code: the sizes, little-endian order, the field order and
// the meaning of the counter word (bit 31 = recording, bits 0-30 = sample counter). What is not:
// the contents of dataC and of the extra words (only the 24-channel layout names them: TaxDist,
// ampOK, posOK, SensIsRef), the spare value of each pose. Those are kept as they came, never
// checked.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "protocol/device/cs5_layout.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol {

// Every field of a reply, as sent. Arrays hold N x T (sensor-major) or N entries of the layout;
// entries beyond them are unused (zero).
struct Cs5Snapshot {
  Cs5Layout layout = Cs5Layout::Ag500;
  std::uint32_t counter = 0;        // bits 0-30 of the first word
  bool sweep_recording = false;     // bit 31 of the first word
  std::uint32_t sweep_number = 0;
  std::array<float, kMaxAmplitudes> data_s{};  // normalised amplitudes, index T c + t
  std::array<float, kMaxAmplitudes> data_c{};  // "empty" per the spec; kept for the round trip
  std::array<std::uint32_t, kCs5ExtraWords> extra{};
  std::array<PosRecord, kMaxSensors> pos{};    // Carstens' real-time solution
  std::array<PosRecord, kMaxSensors> head{};   // 24-channel layout only: head-corrected poses

  const Cs5LayoutInfo& info() const { return cs5LayoutInfo(layout); }
  // The 24-channel layout's extra words (the other layouts leave them empty; these just read
  // the words there).
  float taxDist() const;
  std::uint32_t ampOk() const { return extra[1]; }
  std::uint32_t posOk() const { return extra[2]; }
  std::uint32_t sensIsRef() const { return extra[3]; }
  void setTaxDist(float v);
  void setAmpOk(std::uint32_t mask) { extra[1] = mask; }
  void setPosOk(std::uint32_t mask) { extra[2] = mask; }
  void setSensIsRef(std::uint32_t mask) { extra[3] = mask; }
  // The counter word as sent: counter | recording bit.
  std::uint32_t counterWord() const {
    return (counter & kCs5CounterMask) | (sweep_recording ? kCs5RecordingBit : 0u);
  }
};

// Decodes a reply whose layout follows from its size. Throws FormatError naming the size and the
// four valid ones for any other size.
Cs5Snapshot decodeCs5Snapshot(const std::uint8_t* data, std::size_t size);
// Decodes a reply of a known layout. Throws FormatError unless size is that layout's.
void decodeCs5Snapshot(const std::uint8_t* data, std::size_t size, Cs5Layout layout, Cs5Snapshot& out);

// Writes the reply (exactly info().reply_bytes bytes). Float bits are copied, not converted, so
// decode(encode(s)) == s and encode(decode(bytes)) == bytes, NaN payloads included.
void encodeCs5Snapshot(const Cs5Snapshot& snapshot, std::uint8_t* out);
std::vector<std::uint8_t> encodeCs5Snapshot(const Cs5Snapshot& snapshot);

// True when every byte of the reply is zero: what cs5recorder seems to answer before it has a
// sample ("first call seems to return all zeros", lida_rtmon2file.m). Not a sample.
bool isEmptyCs5Reply(const std::uint8_t* data, std::size_t size);

// What the AG500 layout becomes; the AG501 layouts always become Poses (the pipeline's solver
// models the AG500 only and must never get AG501 amplitudes).
enum class Cs5Ag500Frames { Amplitudes, Poses };

// Fills a Frame from a snapshot: amplitudes in amp[] (transmitters = T, for every kind, so a
// recording keeps them), Carstens' poses in poses[].record, the 24-channel head block in
// head_poses, the stamp (counter, recording bit, sweep number). valid_mask: Amplitudes frames,
// a channel's T values all finite; Poses frames, x, y, z finite and (24 channels) its posOK bit.
// seq, t_device_s and t_received_ns are the caller's (left as they are).
void cs5SnapshotToFrame(const Cs5Snapshot& snapshot, Cs5Ag500Frames ag500, Frame& out);

}  // namespace emalive::protocol
