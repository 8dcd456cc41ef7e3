#pragma once
// Encodes AG500 amplitude frames (Frame::isAg500Amplitudes) into device-link version 1 bytes (see
// link_format.hpp). Used by the fake device, tests and benchmarks; a real device firmware would do
// the same. The link carries 12 x 6 amplitudes only: callers check the frame's shape first.
#include <array>
#include <cstdint>
#include <vector>

#include "protocol/frame.hpp"
#include "protocol/link/link_format.hpp"

namespace emalive::protocol::link {

using EncodedFrame = std::array<std::uint8_t, kFrameSize>;

// The wire bytes of one frame. The sequence number is sent modulo 2^32; the device timestamp is
// rounded to whole microseconds (negative times are sent as 0); bits 12..15 of valid_mask are
// cleared.
EncodedFrame encodeFrame(const Frame& frame);

// Appends the wire bytes of one frame to out.
void appendFrame(const Frame& frame, std::vector<std::uint8_t>& out);

}  // namespace emalive::protocol::link
