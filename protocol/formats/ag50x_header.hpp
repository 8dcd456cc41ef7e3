#pragma once
// The ASCII header of AG50x (AG501) .amp and .pos files:
//   "AG50xDATA_V00y\n" (y = 1..3), the total header size as 8 decimal digits + "\n",
//   "key=value\n" lines (NumberOfChannels, SamplingFrequencyHz, provenance; amp files add one
//   "Calf_Channel_k=[ c1 ... c9 ]" line per channel), then NUL (V002: and 0x1A) padding up to
//   the stated size. Float32 little-endian data follows.
#include <cstdint>
#include <string>

#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol::detail {

constexpr int kAg50xTransmitters = 9;
constexpr std::uint32_t kAg50xMaxHeaderBytes = 1u << 20;  // sanity cap (real: ~400 bytes)

// Reads and checks the header at the start of `file` and leaves the file at the first data byte.
// `expected` is Ag50xAmp, Ag50xPos or Auto (then the Calf_Channel_ lines decide). Checks that the
// data part is a whole number of frames and fills header.samples.
SweepHeader readAg50xHeader(BinaryFileReader& file, SweepFormat expected);

// The header bytes a V003 file for `header` starts with. Keys are written in order; the values of
// NumberOfChannels and SamplingFrequencyHz are set from header.channels / rate_hz (added first
// when missing). An amp header without Calf_Channel_ keys gets them from header.calibration, or
// factors of 1. Size = max(content + 1 NUL, header.header_bytes).
std::string ag50xHeaderBytes(const SweepHeader& header, SweepFormat format);

// "250" for integral rates, else the shortest round-trip decimal.
std::string formatRate(double rate_hz);

}  // namespace emalive::protocol::detail
