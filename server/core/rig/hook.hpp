#pragma once
// Blender's hook modifier reduced to translation: a hooked control point moves by
// f · (coil(t) − coil(bind)), f = strength × falloff(d), d = distance of the point's rest
// position from the hook centre (the coil's bind position). Falloff shapes as in Blender's
// MOD_hook.c with fac = 1 − d/r; beyond the radius r the factor is 0 (except for None, which
// ignores distance altogether).
#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace emalive::core::rig {

enum class FalloffShape { None, Constant, Linear, Smooth, Sharp, Root, Sphere, InverseSquare };

// "none", "constant", "linear", "smooth", "sharp", "root", "sphere", "inverse_square".
std::string_view falloffShapeName(FalloffShape shape);
std::optional<FalloffShape> falloffShapeFromName(std::string_view name);

// strength × falloff(distance); radius_mm must be > 0 unless shape is None.
double hookFactor(FalloffShape shape, double strength, double radius_mm, double distance_mm);

struct Hook {
  int sensor = 0;                   // slot in the rig's sensor list
  std::vector<int> points;          // control point indices moved by this hook
  double strength = 1.0;
  FalloffShape falloff = FalloffShape::None;
  double radius_mm = 0.0;
};

}  // namespace emalive::core::rig
