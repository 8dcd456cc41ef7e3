// Fuzz target: the biofeedback target-set reader (server/core/targets/target_set_json). Any input
// either parses into a set whose JSON form parses back to the same set, or throws
// TargetSetError naming the field; nothing else. A parsed set is then scored for a few frames
// (NaN and far positions included): scores stay in [0, 1].
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include "server/core/targets/target_scorer.hpp"
#include "server/core/targets/target_set_json.hpp"

using namespace emalive::core;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  TargetSet set;
  try {
    set = targetSetFromJson(text, "fuzz");
  } catch (const TargetSetError&) {
    return 0;
  }
  const std::string once = targetSetToJson(set);
  try {
    if (targetSetToJson(targetSetFromJson(once, "again")) != once) std::abort();
  } catch (const TargetSetError&) {
    std::abort();
  }
  TargetScorer scorer(set);
  scorer.start();
  std::vector<Eigen::Vector3d> pos(set.targets.size());
  std::vector<TargetReading> readings;
  std::vector<TargetEvent> events;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 8; ++k) {
    for (std::size_t i = 0; i < pos.size(); ++i)
      pos[i] = k % 3 == 2 ? Eigen::Vector3d(nan, nan, nan) : set.targets[i].center_mm * (k % 2);
    TargetFrameInput in;
    in.seq = static_cast<std::uint64_t>(k);
    in.t_device_s = k * 0.3;
    in.sensor_mm = &pos;
    scorer.update(in, readings, events);
    for (const TargetReading& r : readings)
      if (!(r.score >= 0 && r.score <= 1)) std::abort();
  }
  return 0;
}
