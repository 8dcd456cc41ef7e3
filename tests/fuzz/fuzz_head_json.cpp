// Fuzz target: the sensor-layout, head-frame and palate JSON parsers. Any input either parses or
// throws LayoutError naming the key; nothing else may escape, crash or hang.
#include <cstddef>
#include <cstdint>
#include <string>

#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/palate_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using namespace emalive::core;
  try {
    const SensorLayout l = layoutFromJson(text, "fuzz.json");
    (void)layoutFromJson(layoutToJson(l), "again.json");  // what we write, we read
  } catch (const LayoutError&) {
  }
  try {
    const HeadFrame f = headFrameFromJson(text, "fuzz.json");
    (void)headFrameFromJson(headFrameToJson(f), "again.json");
  } catch (const LayoutError&) {
  }
  try {
    (void)palateFromJson(text, "fuzz.json");
  } catch (const LayoutError&) {
  }
  return 0;
}
