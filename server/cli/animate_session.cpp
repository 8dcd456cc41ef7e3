#include "server/cli/animate_session.hpp"

#include <filesystem>
#include <limits>
#include <optional>

#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/cli/progress_bar.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/head_tracker.hpp"

namespace emalive::cli {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The layout as `solve --head-corrected` picks it: --layout, else layout.json beside IN, else mngu0.
core::SensorLayout layoutFor(const SessionOptions& options, const std::string& in_path) {
  if (!options.layout.empty()) return loadLayout(options.layout);
  const auto beside = std::filesystem::path(in_path).parent_path() / "layout.json";
  return loadLayout(std::filesystem::exists(beside) ? beside.string() : "mngu0");
}

}  // namespace

std::vector<int> mapSensors(const std::vector<std::string>& rig_sensors, const std::vector<std::string>& channel_names,
                            const std::vector<std::string>& map, const std::string& in_path) {
  constexpr int kUnset = -2;
  std::vector<int> slot(rig_sensors.size(), kUnset);
  auto channelOf = [&](const std::string& name) {
    for (std::size_t c = 0; c < channel_names.size(); ++c)
      if (channel_names[c] == name) return static_cast<int>(c);
    return -1;
  };
  for (const std::string& item : map) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw UsageError("--map " + item + ": expected RIG=SESSION (e.g. T1=TT) or RIG=- to hold a rig sensor still");
    const std::string rig = item.substr(0, eq), session = item.substr(eq + 1);
    std::size_t s = 0;
    while (s < rig_sensors.size() && rig_sensors[s] != rig) ++s;
    if (s == rig_sensors.size())
      throw UsageError("--map " + item + ": the rig has no sensor '" + rig + "' (it reads " + joined(rig_sensors) + ")");
    if (session == "-") {
      slot[s] = -1;
      continue;
    }
    const int c = channelOf(session);
    if (c < 0)
      throw UsageError("--map " + item + ": the session has no sensor '" + session + "' (it has " +
                       joined(channel_names) + ")");
    slot[s] = c;
  }
  for (std::size_t s = 0; s < slot.size(); ++s) {
    if (slot[s] != kUnset) continue;
    slot[s] = channelOf(rig_sensors[s]);
    if (slot[s] < 0)
      throw DataError(in_path + ": the rig needs a sensor named '" + rig_sensors[s] + "', the session has none (" +
                      joined(channel_names) + "); map one with --map " + rig_sensors[s] + "=NAME, or --map " +
                      rig_sensors[s] + "=- to hold it at its bind position");
  }
  return slot;
}

std::uint64_t headerSampleCount(const std::string& in_path) {
  const protocol::SweepFormat f = protocol::detectFormat(in_path);
  if (protocol::isAmplitudeFormat(f)) {
    protocol::AmpReadOptions ao;
    ao.allow_non_finite = true;
    return protocol::AmpStreamReader(in_path, f, ao).header().samples.value_or(0);
  }
  return protocol::PosStreamReader(in_path, f).header().samples.value_or(0);
}

SessionCoils loadSessionCoils(const std::string& in_path, const std::vector<std::string>& rig_sensors,
                              const SessionOptions& options, ProgressBar* bar) {
  SessionCoils out;
  out.rig_sensors = rig_sensors;
  PoseSweepReader reader(in_path);
  out.solved = reader.solving();
  out.rate_hz = options.sample_rate_hz > 0 ? options.sample_rate_hz : reader.rateHz() > 0 ? reader.rateHz() : 200.0;
  const core::SensorLayout layout = layoutFor(options, in_path);
  out.layout_name = layout.name;
  std::vector<std::string> names(static_cast<std::size_t>(reader.channels()));
  for (int c = 0; c < reader.channels(); ++c)
    names[c] = c < layout.channelCount() ? layout.channels[c].name : "ch" + std::to_string(c + 1);
  out.channels = mapSensors(rig_sensors, names, options.map, in_path);
  for (int c : out.channels) out.sources.push_back(c >= 0 ? names[c] : "");

  // All poses first: the head frame by the reference rule needs the first fully solved sample.
  std::vector<std::vector<core::CoilPose>> poses;
  std::vector<core::CoilPose> p;
  while (reader.next(p)) {
    poses.push_back(p);
    if (bar) bar->update(poses.size());
  }
  if (poses.empty()) throw DataError(in_path + ": the file has no samples");

  std::optional<core::HeadTracker> tracker;
  if (options.head_correct) {
    if (!options.head_frame.empty()) {
      tracker.emplace(core::headFrameFromJson(protocol::readWholeFile(options.head_frame), options.head_frame));
    } else {
      std::string why = "the file has no samples";
      for (const auto& sample : poses)
        if (auto frame = core::headFrameFromReferences(layout, sample, -1, &why)) {
          tracker.emplace(*frame);
          break;
        }
      if (!tracker)
        throw DataError(in_path + ": no sample has every reference coil of layout '" + layout.name + "' solved (" +
                        why + "); head correction is impossible (pass --layout, --head-frame, or --no-head-correction)");
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index slots = static_cast<Eigen::Index>(rig_sensors.size());
  out.samples.reserve(poses.size());
  for (const auto& sample : poses) {
    Eigen::Matrix3Xd m = Eigen::Matrix3Xd::Constant(3, slots, nan);
    core::HeadFit fit;
    if (tracker) {
      fit = tracker->fit(sample);
      if (!fit.ok) ++out.head_unfitted;
    }
    for (Eigen::Index s = 0; s < slots; ++s) {
      const int c = out.channels[static_cast<std::size_t>(s)];
      if (c < 0) continue;
      const core::CoilPose pose = tracker ? core::HeadTracker::toHead(fit, sample[c]) : sample[c];
      if (pose.valid()) m.col(s) = pose.pos_mm;
    }
    out.samples.push_back(std::move(m));
  }
  return out;
}

}  // namespace emalive::cli
