#include "server/daemon/stages/targets_stage.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "protocol/formats/pos_stream.hpp"
#include "server/core/targets/midsagittal_section.hpp"
#include "server/core/targets/target_set_json.hpp"

namespace emalive::server {
namespace {

using nlohmann::json;

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json round3(const Eigen::Vector3d& v) {
  auto r = [](double x) { return std::round(x * 1000.0) / 1000.0; };
  return json::array({r(v.x()), r(v.y()), r(v.z())});
}

json eventJson(const core::TargetEvent& e, const core::TargetSet& set) {
  json j = {{"type", "target_event"}, {"event", core::toString(e.kind)}, {"seq", e.seq}, {"t_device", e.t_device_s}};
  j["target"] = e.target >= 0 ? json(set.targets[static_cast<std::size_t>(e.target)].name) : json(nullptr);
  if (e.trial > 0) j["trial"] = e.trial;
  if (e.kind == core::TargetEventKind::TrialEnd) {
    j["hit"] = e.hit;
    j["time_to_hit_s"] = number(e.time_to_hit_s);
    j["score"] = e.mean_score;
    j["peak_score"] = e.peak_score;
    j["stopped"] = e.stopped;
  }
  return j;
}

}  // namespace

TargetsStage::TargetsStage(const core::SensorLayout& layout, const Eigen::Matrix3Xi* tongue_triangles)
    : layout_(layout), tongue_triangles_(tongue_triangles) {}

int TargetsStage::resolve(const std::string& sensor) const {
  for (int c = 0; c < layout_.channelCount(); ++c)
    if (layout_.channels[static_cast<std::size_t>(c)].name == sensor) return c;
  if (const auto role = core::roleFromName(sensor)) return layout_.findRole(*role);
  return -1;
}

void TargetsStage::loadTrajectories(core::TargetSet& set, const std::string& base) const {
  for (std::size_t i = 0; i < set.targets.size(); ++i) {
    core::Target& t = set.targets[i];
    if (!t.trajectory) continue;
    core::TrajectoryPath& path = *t.trajectory;
    const std::string field = "targets[" + std::to_string(i) + "].path";
    const int channel = resolve(path.file_sensor);
    if (channel < 0)
      throw core::TargetSetError("target set", field + ".sensor", "a sensor name or role of layout " + layout_.name,
                                 "'" + path.file_sensor + "'");
    std::filesystem::path file = path.file;
    if (file.is_relative() && !base.empty()) file = std::filesystem::path(base) / file;
    protocol::PosStreamReader reader(file.string());
    const protocol::SweepHeader& h = reader.header();
    if (channel >= h.channels)
      throw core::TargetSetError(file.string(), field + ".sensor",
                                 "a channel the file has (it has " + std::to_string(h.channels) + ")",
                                 "channel " + std::to_string(channel + 1));
    std::vector<protocol::PosRecord> rec(static_cast<std::size_t>(h.channels));
    path.t_s.clear();
    path.centre_mm.clear();
    for (std::uint64_t k = 0; reader.next(rec.data()); ++k) {
      const protocol::PosRecord& r = rec[static_cast<std::size_t>(channel)];
      const Eigen::Vector3d p(r.x_mm, r.y_mm, r.z_mm);
      if (!p.allFinite()) continue;  // a missing sample: interpolated over
      path.t_s.push_back(double(k) / h.rate_hz);
      path.centre_mm.push_back(p);
    }
    if (path.t_s.size() < 2)
      throw core::TargetSetError(file.string(), field + ".file", "at least two samples with a position of channel " +
                                                                     std::to_string(channel + 1),
                                 std::to_string(path.t_s.size()));
    const double t0 = path.t_s.front();
    for (double& t : path.t_s) t -= t0;
  }
}

std::string TargetsStage::setTargets(std::optional<core::TargetSet> set) {
  std::vector<int> channels;
  bool any_contour = false;
  if (set) {
    for (std::size_t i = 0; i < set->targets.size(); ++i) {
      const core::Target& t = set->targets[i];
      const std::string field = "targets[" + std::to_string(i) + "]";
      if (t.shape == core::TargetShape::Contour) {
        if (!tongue_triangles_)
          throw core::TargetSetError("target set", field + ".shape", "a sphere or path (a contour target needs a rig)",
                                     "\"contour\"");
        any_contour = true;
        channels.push_back(-1);
        continue;
      }
      const int c = resolve(t.sensor);
      if (c < 0)
        throw core::TargetSetError("target set", field + ".sensor", "a sensor name or role of layout " + layout_.name,
                                   "'" + t.sensor + "'");
      if (t.trajectory && t.trajectory->t_s.size() < 2)
        throw core::TargetSetError("target set", field + ".path", "a loaded recording", "none loaded");
      channels.push_back(c);
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  scorer_.reset();
  if (set) scorer_.emplace(std::move(*set));
  channel_ = std::move(channels);
  any_contour_ = any_contour;
  return setMessageLocked();
}

bool TargetsStage::control(TargetControl what, std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!scorer_) {
    why = "no target set (send one with a targets message or serve --targets)";
    return false;
  }
  bool ok = false;
  switch (what) {
    case TargetControl::Start: ok = scorer_->start(); break;
    case TargetControl::Pause: ok = scorer_->pause(); break;
    case TargetControl::Resume: ok = scorer_->resume(); break;
    case TargetControl::Stop: ok = scorer_->stop(); break;
  }
  if (!ok) why = std::string("the sequence is ") + core::toString(scorer_->state());
  return ok;
}

std::string TargetsStage::summaryJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!scorer_) return json{{"active", false}}.dump();
  return json{{"active", true},
              {"targets", scorer_->set().targets.size()},
              {"state", core::toString(scorer_->state())},
              {"trial", scorer_->currentTrial()},
              {"trials", scorer_->trialCount()}}
      .dump();
}

std::string TargetsStage::setMessageLocked() const {
  if (!scorer_) return json{{"type", "target_set"}, {"set", nullptr}}.dump();
  return json{{"type", "target_set"},
              {"set", json::parse(core::targetSetToJson(scorer_->set()))},
              {"state", core::toString(scorer_->state())}}
      .dump();
}

std::string TargetsStage::setMessage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scorer_ ? setMessageLocked() : "";
}

void TargetsStage::process(PipelineFrame& frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!scorer_) return;
  const core::TargetSet& set = scorer_->set();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  sensor_mm_.resize(set.targets.size());
  for (std::size_t i = 0; i < set.targets.size(); ++i) {
    const int c = channel_[i];
    const bool ok = c >= 0 && static_cast<std::size_t>(c) < frame.poses.size() && frame.poses[static_cast<std::size_t>(c)].hasPose();
    sensor_mm_[i] = ok ? frame.poses[static_cast<std::size_t>(c)].pos_mm : Eigen::Vector3d::Constant(kNaN);
  }
  section_.clear();
  if (any_contour_ && frame.mesh && tongue_triangles_)
    section_ = core::midsagittalSection(frame.mesh->tongue_xyz.data(), static_cast<int>(frame.mesh->tongue_xyz.size() / 3),
                                        *tongue_triangles_);
  core::TargetFrameInput in;
  in.seq = frame.input ? frame.input->seq : 0;
  in.t_device_s = frame.input ? frame.input->t_device_s : 0.0;
  in.sensor_mm = &sensor_mm_;
  in.tongue_section = &section_;
  events_.clear();
  scorer_->update(in, readings_, events_);

  json targets = json::array();
  for (std::size_t i = 0; i < set.targets.size(); ++i) {
    const core::Target& t = set.targets[i];
    const core::TargetReading& r = readings_[i];
    json j = {{"name", t.name},
              {"distance_mm", number(r.distance_mm)},
              {"score", std::round(r.score * 1e4) / 1e4},
              {"inside", r.inside},
              {"active", r.active}};
    if (t.shape == core::TargetShape::Contour) j["max_mm"] = number(r.max_mm);
    else j["centre_mm"] = round3(r.centre_mm);
    targets.push_back(std::move(j));
  }
  json msg = {{"type", "targets"}, {"seq", in.seq}, {"t_device", in.t_device_s}, {"state", core::toString(scorer_->state())},
              {"targets", std::move(targets)}};
  if (scorer_->currentTrial() > 0) msg["trial"] = scorer_->currentTrial();
  frame.targets_message = msg.dump(-1, ' ', false, json::error_handler_t::replace);
  for (const core::TargetEvent& e : events_) frame.target_events.push_back(eventJson(e, set).dump());
  // A sequence that changed state by itself (done) or by a command: viewers redraw from the set message.
  for (const core::TargetEvent& e : events_)
    if (e.kind == core::TargetEventKind::SequenceEnd) frame.target_set_message = setMessageLocked();
}

}  // namespace emalive::server
