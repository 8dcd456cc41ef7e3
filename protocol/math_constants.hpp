#pragma once
// pi and the degree/radian factors, once for the whole project (M_PI is not standard C++17).
namespace emalive {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRadPerDeg = kPi / 180.0;

}  // namespace emalive
