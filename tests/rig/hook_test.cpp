#include "server/core/rig/hook.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace emalive::core::rig;

TEST(HookFalloff, ShapesMatchBlendersFormulas) {
  const double r = 20.0, d = 5.0, s = 0.8;
  const double fac = 1.0 - d / r;  // 0.75
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Linear, s, r, d), s * 0.75);
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Smooth, s, r, d), s * (3 * 0.5625 - 2 * 0.421875));
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Sharp, s, r, d), s * 0.5625);
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Root, s, r, d), s * std::sqrt(fac));
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Sphere, s, r, d), s * std::sqrt(2 * fac - fac * fac));
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::InverseSquare, s, r, d), s * (1.0 - 25.0 / 400.0));
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::Constant, s, r, d), s);
}

TEST(HookFalloff, NoneIgnoresDistanceOthersVanishBeyondTheRadius) {
  EXPECT_DOUBLE_EQ(hookFactor(FalloffShape::None, 0.5, 0.0, 1000.0), 0.5);
  for (FalloffShape f : {FalloffShape::Constant, FalloffShape::Linear, FalloffShape::Smooth,
                         FalloffShape::Sharp, FalloffShape::Root, FalloffShape::Sphere,
                         FalloffShape::InverseSquare}) {
    EXPECT_EQ(hookFactor(f, 1.0, 10.0, 10.5), 0.0) << falloffShapeName(f);
    EXPECT_EQ(hookFactor(f, 1.0, 10.0, 0.0), 1.0) << falloffShapeName(f);
    // Monotone non-increasing in distance.
    double prev = 1.0;
    for (double d = 0.0; d <= 10.0; d += 0.5) {
      const double v = hookFactor(f, 1.0, 10.0, d);
      EXPECT_LE(v, prev + 1e-12) << falloffShapeName(f) << " d=" << d;
      EXPECT_GE(v, 0.0);
      prev = v;
    }
  }
}

TEST(HookFalloff, NamesRoundTrip) {
  for (FalloffShape f : {FalloffShape::None, FalloffShape::Constant, FalloffShape::Linear,
                         FalloffShape::Smooth, FalloffShape::Sharp, FalloffShape::Root,
                         FalloffShape::Sphere, FalloffShape::InverseSquare})
    EXPECT_EQ(falloffShapeFromName(falloffShapeName(f)), f);
  EXPECT_FALSE(falloffShapeFromName("gaussian").has_value());
}
