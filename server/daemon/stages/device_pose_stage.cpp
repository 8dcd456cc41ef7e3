#include "server/daemon/stages/device_pose_stage.hpp"

#include <cmath>

#include "protocol/pose_angles.hpp"

namespace emalive::server {

DevicePoseStage::DevicePoseStage(const core::SensorLayout& layout) {
  for (const auto& ch : layout.channels) coil_axis_.push_back(ch.coil_axis);
}

void DevicePoseStage::process(PipelineFrame& f) {
  const protocol::Frame& in = *f.input;
  f.solver_failures = 0;
  f.solver_inputs = 0;
  for (std::size_t c = 0; c < f.poses.size(); ++c) {
    PipelinePose& p = f.poses[c];
    const int ci = static_cast<int>(c);
    if (ci >= in.sensors || !in.channelValid(ci)) {
      p.clear();
      continue;
    }
    const protocol::DevicePose& d = in.poses[c];
    const protocol::PosRecord& r = d.record;
    const Eigen::Vector3d pos(r.x_mm, r.y_mm, r.z_mm);
    if (!pos.allFinite()) {
      p.clear();
      continue;
    }
    p.pos_mm = pos;
    p.rms = r.rms;
    if (d.has_rotation) {
      const Eigen::Quaterniond q(d.q_wxyz[0], d.q_wxyz[1], d.q_wxyz[2], d.q_wxyz[3]);
      if (!(q.norm() > 1e-6)) {
        p.clear();
        continue;
      }
      p.rotation = q.normalized();
      p.has_rotation = true;
      p.axis = p.rotation * Eigen::Vector3d::Unit(c < coil_axis_.size() ? coil_axis_[c] : 2);
    } else {
      const protocol::Vec3 a = protocol::axisFromAngles(r.phi_deg, r.theta_deg);
      p.axis = Eigen::Vector3d(a[0], a[1], a[2]);
      p.rotation.setIdentity();
      p.has_rotation = false;
    }
    // No made-up axis: a record with a position but no finite angles is not a pose.
    if (!p.axis.allFinite()) {
      p.clear();
      continue;
    }
    p.status = protocol::CoilStatus::Ok;
  }
}

}  // namespace emalive::server
