#pragma once
// RTC3D 6D tools <-> protocol::Frame poses, the one place where the NDI Wave's tools meet the
// pipeline's frames (client and simulated device both use it).
//
// Tool -> pose: x, y, z as sent; phi/theta = Carstens angles of the coil axis, taken as the
// rotation applied to the tool's local +z (a Wave 5-DOF sensor reports its axis as local z; the
// pipeline may re-derive it from the quaternion with another local axis per layout); rms = the
// tool's error; extra 0; q_wxyz = the quaternion, has_rotation = true.
// A tool is missing — NaN record, has_rotation false, valid bit clear — when all its bytes are
// 0xFF (NDI's marker), or when a value is not finite or its quaternion's norm is outside
// [0.5, 1.5] (ematoblender's emulator pads with all-zero tools): never garbage in a pose.
// Pure code: no I/O.
#include <cstdint>

#include "protocol/device/rtc3d_data_frame.hpp"
#include "protocol/frame.hpp"

namespace emalive::protocol::rtc3d {

// True if the tool carries a usable pose (see above).
bool toolUsable(const Tool6d& tool);

// The pose of one tool (a missing tool gives the NaN pose).
DevicePose poseFromTool(const Tool6d& tool);

// A pose frame from the first 6D component: kind Poses, sensors = its tool count,
// transmitters 0, valid bits of the usable tools, device.counter = frame number,
// device.timestamp_us, seq = frame number, t_device_s = timestamp x 1e-6. Throws FormatError
// when there is no 6D component or it has more than kMaxSensors tools.
Frame poseFrameFromDataFrame(const DataFrame& frame);

// The 6D item for a frame's sensor: missing (all 0xFF) unless the sensor is valid with a finite
// position and a rotation — the frame's quaternion when it has one, else the smallest rotation
// taking local +z onto the axis of phi/theta (a 5-DOF coil has no roll). rms = the record's rms
// (0 when not finite).
Tool6d toolFromPose(const DevicePose& pose, bool valid);

// A 6D component holding the frame's sensors (frame.sensors tools).
Component toolComponentFromFrame(const Frame& frame, std::uint32_t frame_number, std::uint64_t timestamp_us);

}  // namespace emalive::protocol::rtc3d
