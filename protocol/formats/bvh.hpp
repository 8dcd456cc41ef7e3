#pragma once
// BVH in the EMA convention: one ROOT per coil (or, in the single-root variant, one channel-less
// ROOT with the coils as JOINTs), each with 6 channels X/Y/Z position then X/Y/Z rotation, an
// End Site whose OFFSET is the coil's rest axis (unit vector, default 0 0 -1), Frame Time 1/rate.
// The rotation of a 5-DOF coil is the SHORTEST ARC taking the End Site axis onto the coil axis,
// decomposed as R = Rx(a) * Ry(b) * Rz(c) (the channel order; degrees). Positions in millimetres.
//
// Channel names are "XPosition ..." (the EMA files' spelling) in the multi-root variant and
// "Xposition ... Xrotation" in the single-root one, because three.js's BVHLoader compares channel
// names case-sensitively and parses only the first ROOT. Blender accepts both.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/formats/pos_record.hpp"
#include "protocol/pose_angles.hpp"  // axisFromAngles
#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

struct BvhLayout {
  std::vector<std::string> names;  // one per coil; made unique and BVH-safe by bvhLayoutFor
  double rate_hz = 200;
  bool single_root = false;
  std::array<float, 3> end_site{0.0f, 0.0f, -1.0f};  // unit rest axis (normalised on use)
};

// Layout for header.channels coils named after header.channel_names ("ch<k>" where missing).
BvhLayout bvhLayoutFor(const SweepHeader& header, bool single_root = false,
                       std::array<float, 3> end_site = {0.0f, 0.0f, -1.0f});

// HIERARCHY ... MOTION, "Frames: <frames>", "Frame Time: <1/rate>", each line ending in "\n".
// The streaming server sends it with frames = 0, then one motion line per sample.
std::string bvhHeaderText(const BvhLayout& layout, std::uint64_t frames = 0);
// One MOTION line (ending in "\n") for layout.names.size() records. NaN values are written as
// "nan" (a missing coil); a coil with NaN phi/theta gets NaN rotations.
std::string bvhMotionLine(const BvhLayout& layout, const PosRecord* records);

// Euler angles (degrees, R = Rx*Ry*Rz) of the shortest-arc rotation taking `from` onto `to`
// (need not be unit length).
std::array<double, 3> shortestArcEulerXyzDeg(const std::array<double, 3>& from,
                                             const std::array<double, 3>& to);

}  // namespace emalive::protocol
