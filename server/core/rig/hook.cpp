#include "server/core/rig/hook.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace emalive::core::rig {

namespace {
constexpr std::array<std::pair<FalloffShape, std::string_view>, 8> kNames{{
    {FalloffShape::None, "none"},
    {FalloffShape::Constant, "constant"},
    {FalloffShape::Linear, "linear"},
    {FalloffShape::Smooth, "smooth"},
    {FalloffShape::Sharp, "sharp"},
    {FalloffShape::Root, "root"},
    {FalloffShape::Sphere, "sphere"},
    {FalloffShape::InverseSquare, "inverse_square"},
}};
}  // namespace

std::string_view falloffShapeName(FalloffShape shape) {
  for (const auto& [s, n] : kNames)
    if (s == shape) return n;
  return "none";
}

std::optional<FalloffShape> falloffShapeFromName(std::string_view name) {
  for (const auto& [s, n] : kNames)
    if (n == name) return s;
  return std::nullopt;
}

double hookFactor(FalloffShape shape, double strength, double radius_mm, double distance_mm) {
  if (shape == FalloffShape::None) return strength;
  if (!(radius_mm > 0.0) || distance_mm > radius_mm) return 0.0;
  if (distance_mm <= 0.0) return strength;
  if (shape == FalloffShape::Constant) return strength;
  if (shape == FalloffShape::InverseSquare)
    return strength * (1.0 - (distance_mm * distance_mm) / (radius_mm * radius_mm));
  const double fac = 1.0 - distance_mm / radius_mm;
  double f = fac;
  switch (shape) {
    case FalloffShape::Linear: f = fac; break;
    case FalloffShape::Smooth: f = 3.0 * fac * fac - 2.0 * fac * fac * fac; break;
    case FalloffShape::Sharp: f = fac * fac; break;
    case FalloffShape::Root: f = std::sqrt(fac); break;
    case FalloffShape::Sphere: f = std::sqrt(2.0 * fac - fac * fac); break;
    default: break;
  }
  return strength * f;
}

}  // namespace emalive::core::rig
