#include "server/daemon/live_palate_stage.hpp"

#include <algorithm>

#include "protocol/messages/server_messages.hpp"

namespace emalive::server {
namespace {

bool isTongue(core::SensorRole r) {
  return r == core::SensorRole::TongueTip || r == core::SensorRole::TongueBlade ||
         r == core::SensorRole::TongueDorsum || r == core::SensorRole::TongueBack;
}

// The upper convex hull in (x, z) of points ordered by decreasing x (Andrew's monotone chain).
// The palate is a vault over the tongue: x bins the tongue only visited low (between two coils'
// ranges, or early in a session) would pull the raw envelope down in spikes; the hull spans
// them at the height of their neighbours, which is what the vault does there.
std::vector<Eigen::Vector3d> upperHull(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector3d> hull;
  for (const Eigen::Vector3d& p : pts) {
    // Walking towards -x, keep only right turns as seen from above (a cap over the points).
    while (hull.size() >= 2) {
      const Eigen::Vector3d& a = hull[hull.size() - 2];
      const Eigen::Vector3d& b = hull.back();
      const double cross = (b.x() - a.x()) * (p.z() - a.z()) - (b.z() - a.z()) * (p.x() - a.x());
      if (cross >= 0.0) break;  // b lies above the chord a-p: keep it
      hull.pop_back();
    }
    hull.push_back(p);
  }
  // Back at every input x (one point per covered bin, as before), on the hull.
  std::vector<Eigen::Vector3d> out;
  std::size_t k = 0;
  for (const Eigen::Vector3d& p : pts) {
    while (k + 2 < hull.size() && hull[k + 1].x() > p.x()) ++k;
    const Eigen::Vector3d& a = hull[k];
    const Eigen::Vector3d& b = hull[std::min(k + 1, hull.size() - 1)];
    const double t = a.x() == b.x() ? 0.0 : (p.x() - a.x()) / (b.x() - a.x());
    out.push_back(Eigen::Vector3d(p.x(), 0.0, a.z() + t * (b.z() - a.z())));
  }
  return out;
}

}  // namespace

LivePalateStage::LivePalateStage(const core::SensorLayout& layout, int interval_frames)
    : interval_frames_(std::max(1, interval_frames)) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (isTongue(layout.channels[c].role)) tongue_channels_.push_back(c);
}

void LivePalateStage::process(PipelineFrame& frame) {
  if (frame.in_head_frame) frame.palate_message = add(frame.poses);
}

std::string LivePalateStage::add(const std::vector<PipelinePose>& coils_head) {
  for (int c : tongue_channels_) {
    if (c >= int(coils_head.size())) continue;
    const PipelinePose& p = coils_head[static_cast<std::size_t>(c)];
    if (!p.hasPose()) continue;
    estimator_.add(p.pos_mm);
  }
  if (++frames_since_ < interval_frames_) return {};
  frames_since_ = 0;
  if (estimator_.version() == sent_version_) return {};
  estimator_.snapshot(snapshot_);
  sent_version_ = snapshot_.version;
  if (snapshot_.points_mm.size() < 2) return {};
  protocol::PalateMessageInfo m;
  for (const Eigen::Vector3d& q : upperHull(snapshot_.points_mm)) m.points_mm.push_back({q.x(), q.y(), q.z()});
  m.segment_starts = {0};
  m.samples = snapshot_.samples;
  m.coverage = snapshot_.coverage;
  m.x_min_mm = snapshot_.x_min_mm;
  m.x_max_mm = snapshot_.x_max_mm;
  return protocol::makePalateMessage(m);
}

}  // namespace emalive::server
