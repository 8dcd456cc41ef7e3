#pragma once
// What `fake-device --protocol cs5|rtc3d` needs from the core: poses for AG500 amplitude
// sessions (Carstens' server solves its own real-time positions; an RTC3D device reports
// poses only), and the cs5 reply layout a sensor layout asks for.
#include <functional>
#include <string>

#include "protocol/frame.hpp"
#include "server/core/sim/sensor_layout.hpp"

namespace emalive::cli {

// A solver for FakeDeviceOptions::solve_poses: the AG500 tracker (all-ones calibration, new T6
// polarity) over successive frames; each solved channel's record is x, y, z, phi, theta, rms, 0.
std::function<void(protocol::Frame&)> makeFakeDevicePoseSolver();

// "ag500", "ag501-12", "ag501-16" or "ag501-24" when the layout is named so (the cs5 reply
// layouts); "" otherwise (the server then picks the layout from the source's frames).
std::string cs5DeviceLayoutFor(const core::SensorLayout& layout);

}  // namespace emalive::cli
