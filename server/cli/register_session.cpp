#include "server/cli/register_session.hpp"

#include <algorithm>
#include <vector>

#include "server/cli/cli_support.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/head_tracker.hpp"

namespace emalive::cli {

namespace {

bool isTongue(core::SensorRole r) {
  using core::SensorRole;
  return r == SensorRole::TongueTip || r == SensorRole::TongueBlade || r == SensorRole::TongueDorsum ||
         r == SensorRole::TongueBack;
}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

SessionContour contourFromSession(const std::string& session, const SessionContourOptions& o) {
  PoseSweepReader reader(session);
  const core::SensorLayout layout = layoutForSweep(o.layout, session);
  if (layout.channelCount() > reader.channels())
    throw UsageError(session + " has " + std::to_string(reader.channels()) + " channels, fewer than the " +
                     std::to_string(layout.channelCount()) + " of layout '" + layout.name + "'");
  std::vector<int> tongue;
  for (int c = 0; c < layout.channelCount(); ++c)
    if (isTongue(layout.channels[static_cast<std::size_t>(c)].role)) tongue.push_back(c);
  if (tongue.empty()) throw UsageError("layout '" + layout.name + "' names no tongue coil to estimate the palate from");
  const int jaw = layout.findRole(core::SensorRole::Jaw);

  std::optional<core::HeadTracker> tracker;
  if (!o.head_frame.empty()) {
    core::HeadFrame f = core::headFrameFromJson(protocol::readWholeFile(o.head_frame), o.head_frame);
    for (const auto& r : f.references)
      if (r.channel >= reader.channels())
        throw UsageError(o.head_frame + ": reference channel " + std::to_string(r.channel + 1) + " is not in " + session);
    tracker.emplace(f);
  } else if (layout.referenceChannels().empty()) {
    throw UsageError("layout '" + layout.name + "' names no reference coil (pass --head-frame HEADFRAME.json)");
  }

  SessionContour out;
  out.tongue_coils = static_cast<int>(tongue.size());
  core::PalateTraceAccumulator acc(o.palate);
  std::vector<double> jx, jy, jz;
  std::vector<core::CoilPose> poses;
  while (reader.next(poses)) {
    ++out.samples;
    if (!tracker) {
      auto f = core::headFrameFromReferences(layout, poses);
      if (!f || f->references.size() != layout.referenceChannels().size()) {
        ++out.unfit;
        continue;
      }
      tracker.emplace(*f);
    }
    const core::HeadFit fit = tracker->fit(poses);
    if (!fit.ok) {
      ++out.unfit;
      continue;
    }
    for (int c : tongue) acc.add(core::HeadTracker::toHead(fit, poses[static_cast<std::size_t>(c)]).pos_mm);
    if (jaw >= 0 && static_cast<int>(jx.size()) < o.bind_samples) {
      const core::CoilPose p = core::HeadTracker::toHead(fit, poses[static_cast<std::size_t>(jaw)]);
      if (p.valid()) jx.push_back(p.pos_mm.x()), jy.push_back(p.pos_mm.y()), jz.push_back(p.pos_mm.z());
    }
  }
  std::string why;
  auto contour = acc.finish(&why);
  if (!contour) throw DataError(session + ": no palate contour from the tongue coils: " + why);
  out.contour = *contour;
  if (!jx.empty()) out.jaw_coil_mm = Eigen::Vector3d(median(jx), median(jy), median(jz));
  return out;
}

}  // namespace emalive::cli
