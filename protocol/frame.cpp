#include "protocol/frame.hpp"

#include <limits>

namespace emalive::protocol {

const char* toString(FrameKind kind) {
  switch (kind) {
    case FrameKind::Amplitudes: return "amplitudes";
    case FrameKind::Poses: return "poses";
  }
  return "unknown";
}

Frame Frame::posesFrame(int n) {
  Frame f;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  f.kind = FrameKind::Poses;
  f.sensors = static_cast<std::uint8_t>(n);
  f.transmitters = 0;
  f.valid_mask = 0;
  for (auto& p : f.poses) p.record = {nan, nan, nan, nan, nan, nan, nan};
  return f;
}

}  // namespace emalive::protocol
