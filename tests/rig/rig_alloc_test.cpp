// Rig::evaluate must not touch the heap (200 Hz real-time path): global operator new is
// replaced in this test binary to count allocations inside evaluate().
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/rig.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

static std::atomic<long> g_allocations{0};

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace emalive::core::rig;

TEST(RigRealTime, EvaluateDoesNotAllocate) {
  for (SkinningMethod m : {SkinningMethod::Linear, SkinningMethod::DualQuaternion}) {
    assets::DemoAssets a = assets::makeDemoAssets();
    a.rig.skinning = m;
    Rig rig(a.rig, a.tongue);
    RigFrame f = rig.makeFrame();
    Eigen::Matrix3Xd c = rig.bindPose();
    std::map<std::string, Eigen::Vector3d> named;
    for (int s = 0; s < 4; ++s) named[rig.sensorNames()[s]] = c.col(s);
    const long before = g_allocations.load();
    for (int i = 0; i < 50; ++i) {
      c(2, 0) += 0.1;
      rig.evaluate(c, f);
      rig.evaluate(named, f);
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(RigRealTime, EvaluateWithCollisionAndPinsDoesNotAllocate) {
  assets::DemoAssets a = assets::makeDemoAssets();
  a.rig.collision.enabled = true;
  a.rig.pins.enabled = true;
  Rig rig(a.rig, a.tongue, a.maxilla, a.mandible);
  RigFrame f = rig.makeFrame();
  Eigen::Matrix3Xd c = rig.bindPose();
  const long before = g_allocations.load();
  int pushed = 0;
  for (int i = 0; i < 50; ++i) {
    for (int s = 0; s < 3; ++s) c(2, s) = rig.bindPose()(2, s) + 0.2 * i;  // up into the palate
    c(2, 3) = rig.bindPose()(2, 3) - 0.1 * i;                             // and the jaw opens
    rig.evaluate(c, f);
    pushed += f.collision_pushed_vertices;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(pushed, 0);  // the contact path ran
  EXPECT_GT(f.pin_max_correction_mm, 0.0f);  // and the pins
}
