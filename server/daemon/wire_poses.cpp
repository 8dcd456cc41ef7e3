#include "server/daemon/wire_poses.hpp"

#include <limits>

#include "protocol/pose_angles.hpp"

namespace emalive::server {

protocol::CoilPose toWire(const PipelinePose& p) {
  protocol::CoilPose w;
  w.status = p.status;
  w.rms = static_cast<float>(p.rms);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < 3; ++k) {
    w.pos_mm[k] = p.hasPose() ? static_cast<float>(p.pos_mm[k]) : nan;
    w.axis[k] = p.hasPose() ? static_cast<float>(p.axis[k]) : nan;
  }
  return w;
}

protocol::PosRecord toPosRecord(const protocol::CoilPose& c) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!protocol::hasPose(c.status)) return {nan, nan, nan, nan, nan, c.rms, 0.0f};
  double phi = 0, theta = 0;
  protocol::anglesFromAxis({c.axis[0], c.axis[1], c.axis[2]}, phi, theta);
  return {c.pos_mm[0], c.pos_mm[1], c.pos_mm[2], float(phi), float(theta), c.rms, 0.0f};
}

}  // namespace emalive::server
