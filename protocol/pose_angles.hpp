#pragma once
// The conversions between the ways devices report a coil's direction, in one place:
//   Carstens angles: phi = azimuth in the x-y plane, theta = elevation, degrees, with
//     axis = (cos theta cos phi, cos theta sin phi, sin theta) (MATLAB sph2cart, the .pos files);
//   a unit quaternion (w, x, y, z) rotating the sensor's own frame into the device frame (NDI
//     RTC3D 6D items): the coil axis is one local axis of that frame mapped by the rotation.
// Double precision; callers round to float for records.
#include <array>

#include "protocol/math_constants.hpp"

namespace emalive::protocol {

using Vec3 = std::array<double, 3>;
using QuatWxyz = std::array<double, 4>;

using emalive::kDegPerRad;
using emalive::kPi;

// Unit axis from Carstens phi/theta (degrees).
Vec3 axisFromAngles(double phi_deg, double theta_deg);
// phi/theta (degrees) of a non-zero axis; theta in [-90, 90], phi in (-180, 180].
void anglesFromAxis(const Vec3& axis, double& phi_deg, double& theta_deg);
// R(q) e_local for local axis 0 (x), 1 (y) or 2 (z); q need not be exactly unit (normalised).
Vec3 rotateLocalAxis(const QuatWxyz& q, int local_axis);
// The smallest rotation taking local +z onto `axis` (a 5-DOF coil has no roll: this is the
// quaternion a simulated 6D item carries for it).
QuatWxyz quaternionFromZAxis(const Vec3& axis);

}  // namespace emalive::protocol
