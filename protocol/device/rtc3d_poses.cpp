#include "protocol/device/rtc3d_poses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "protocol/format_error.hpp"
#include "protocol/pose_angles.hpp"

namespace emalive::protocol::rtc3d {

bool toolUsable(const Tool6d& t) {
  if (t.isMissing()) return false;
  for (float v : {t.q0, t.qx, t.qy, t.qz, t.x_mm, t.y_mm, t.z_mm})
    if (!std::isfinite(v)) return false;
  const double n2 = double(t.q0) * t.q0 + double(t.qx) * t.qx + double(t.qy) * t.qy + double(t.qz) * t.qz;
  return n2 >= 0.25 && n2 <= 2.25;
}

DevicePose poseFromTool(const Tool6d& t) {
  DevicePose pose;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!toolUsable(t)) {
    pose.record = {nan, nan, nan, nan, nan, nan, nan};
    pose.has_rotation = false;
    return pose;
  }
  const QuatWxyz q = {t.q0, t.qx, t.qy, t.qz};
  double phi = 0, theta = 0;
  anglesFromAxis(rotateLocalAxis(q, 2), phi, theta);
  pose.record = {t.x_mm, t.y_mm, t.z_mm, static_cast<float>(phi), static_cast<float>(theta), t.rms_error, 0.0f};
  pose.q_wxyz = {t.q0, t.qx, t.qy, t.qz};
  pose.has_rotation = true;
  return pose;
}

Frame poseFrameFromDataFrame(const DataFrame& frame) {
  const Component* c = frame.find(ComponentType::Tool6d);
  if (!c) throw FormatError::inFile("RTC3D data frame", "a 6D component", "none among " + std::to_string(frame.components.size()) + " components");
  if (c->tools.size() > static_cast<std::size_t>(kMaxSensors))
    throw FormatError::inFile("RTC3D data frame", "at most " + std::to_string(kMaxSensors) + " 6D tools",
                              std::to_string(c->tools.size()) + " tools");
  const int n = static_cast<int>(c->tools.size());
  Frame f = Frame::posesFrame(n);
  for (int i = 0; i < n; ++i) {
    const Tool6d& t = c->tools[static_cast<std::size_t>(i)];
    f.poses[static_cast<std::size_t>(i)] = poseFromTool(t);
    if (toolUsable(t)) f.valid_mask |= 1u << i;
  }
  f.device.counter = c->frame_number;
  f.device.timestamp_us = c->timestamp_us;
  f.seq = c->frame_number;
  f.t_device_s = static_cast<double>(c->timestamp_us) * 1e-6;
  return f;
}

Tool6d toolFromPose(const DevicePose& pose, bool valid) {
  const PosRecord& r = pose.record;
  if (!valid || !std::isfinite(r.x_mm) || !std::isfinite(r.y_mm) || !std::isfinite(r.z_mm)) return Tool6d::missing();
  QuatWxyz q;
  if (pose.has_rotation) {
    q = {pose.q_wxyz[0], pose.q_wxyz[1], pose.q_wxyz[2], pose.q_wxyz[3]};
  } else {
    if (!std::isfinite(r.phi_deg) || !std::isfinite(r.theta_deg)) return Tool6d::missing();
    q = quaternionFromZAxis(axisFromAngles(r.phi_deg, r.theta_deg));
  }
  for (double v : q)
    if (!std::isfinite(v)) return Tool6d::missing();
  const float rms = std::isfinite(r.rms) ? r.rms : 0.0f;
  return {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]), static_cast<float>(q[3]),
          r.x_mm, r.y_mm, r.z_mm, rms};
}

Component toolComponentFromFrame(const Frame& frame, std::uint32_t frame_number, std::uint64_t timestamp_us) {
  Component c;
  c.type = static_cast<std::uint32_t>(ComponentType::Tool6d);
  c.frame_number = frame_number;
  c.timestamp_us = timestamp_us;
  const int n = std::min<int>(frame.sensors, kMaxSensors);
  c.tools.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) c.tools.push_back(toolFromPose(frame.poses[static_cast<std::size_t>(i)], frame.channelValid(i)));
  return c;
}

}  // namespace emalive::protocol::rtc3d
