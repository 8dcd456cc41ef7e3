#pragma once
// AG500 transmitter geometry (spec ag500.md §2), expressed in the Autokal frame in millimetres,
// the frame of every amp/pos file and of all user-facing output.
#include <Eigen/Core>
#include <array>

namespace emalive::core {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;

constexpr int kTransmitters = 6;
// Transmitter radius of the TAPAD frame: coil i sits at kTransmitterRadius_m * c_i.
constexpr double kTransmitterRadius_m = 0.3375;
constexpr double kTransmitterRadius_mm = 337.5;

// Which sign the x component of transmitter 6's axis has: -1 on "new" AG500 systems (the default,
// and the one matching the TAPADM demo data), +1 on "old" ones. A device setting.
enum class T6Polarity { New, Old };

// Rotation taking Autokal directions into the TAPAD frame: p_tapad = R_tapad_autokal * p_autokal / 1000.
Mat3 rotationTapadFromAutokal();

// Transmitter centre c_i (unit vector, TAPAD frame), transmitter index 0..5.
Vec3 transmitterCentreTapad(int transmitter);
// Transmitter coil axis m_i (unit vector, TAPAD frame).
Vec3 transmitterAxisTapad(int transmitter, T6Polarity polarity);
// Normalisation signs: K_i = RK^3 * sign_i makes a sensor at the origin parallel to transmitter
// 1's field read magnitude 1.
double transmitterGainSign(int transmitter);

}  // namespace emalive::core
