#include "server/daemon/live_palate_stage.hpp"

#include <algorithm>

#include "protocol/messages/server_messages.hpp"

namespace emalive::server {
namespace {

bool isTongue(core::SensorRole r) {
  return r == core::SensorRole::TongueTip || r == core::SensorRole::TongueBlade ||
         r == core::SensorRole::TongueDorsum || r == core::SensorRole::TongueBack;
}

}  // namespace

LivePalateStage::LivePalateStage(const core::SensorLayout& layout, int interval_frames)
    : interval_frames_(std::max(1, interval_frames)) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (isTongue(layout.channels[c].role)) tongue_channels_.push_back(c);
}

std::string LivePalateStage::add(const std::vector<protocol::CoilPose>& coils_head) {
  for (int c : tongue_channels_) {
    if (c >= int(coils_head.size())) continue;
    const protocol::CoilPose& p = coils_head[c];
    if (p.status != protocol::CoilStatus::Ok && p.status != protocol::CoilStatus::Recovered) continue;
    estimator_.add(Eigen::Vector3d(p.pos_mm[0], p.pos_mm[1], p.pos_mm[2]));
  }
  if (++frames_since_ < interval_frames_) return {};
  frames_since_ = 0;
  if (estimator_.version() == sent_version_) return {};
  estimator_.snapshot(snapshot_);
  sent_version_ = snapshot_.version;
  if (snapshot_.points_mm.size() < 2) return {};
  protocol::PalateMessageInfo m;
  for (const Eigen::Vector3d& q : snapshot_.points_mm) m.points_mm.push_back({q.x(), q.y(), q.z()});
  m.segment_starts = snapshot_.segment_starts;
  m.samples = snapshot_.samples;
  m.coverage = snapshot_.coverage;
  m.x_min_mm = snapshot_.x_min_mm;
  m.x_max_mm = snapshot_.x_max_mm;
  return protocol::makePalateMessage(m);
}

}  // namespace emalive::server
