#pragma once
// Helpers shared by `emalive simulate`, `biteplate` and `palate` (header-only so that no build
// list changes): sensor layouts by name or file, text files, and a pose reader that takes any
// position file (or an AG500 .amp file, solved on the fly).
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/daemon/layout_files.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/sim/coil_pose.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "protocol/read_file.hpp"

namespace emalive::cli {


inline void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw DataError("cannot write " + path);
}

// NAME or FILE.json, as serve finds it (server/daemon/layout_files.hpp); an unknown name is a
// usage error (exit 2).
inline core::SensorLayout loadLayout(const std::string& name_or_file) {
  try {
    return server::loadSensorLayout(name_or_file);
  } catch (const server::UnknownLayoutError& e) {
    throw UsageError(e.what());
  }
}

// --layout when given, else layout.json beside the sweep (what `emalive simulate` writes).
inline core::SensorLayout layoutForSweep(const std::string& option, const std::string& sweep) {
  if (!option.empty()) return loadLayout(option);
  const auto beside = std::filesystem::path(sweep).parent_path() / "layout.json";
  if (std::filesystem::exists(beside)) return loadLayout(beside.string());
  throw UsageError("no sensor layout: pass --layout NAME|FILE.json (no layout.json beside " + sweep + ")");
}

inline core::CoilPose coilPoseFromRecord(const protocol::PosRecord& r) {
  core::CoilPose p{{r.x_mm, r.y_mm, r.z_mm}, core::axisFromAngles_deg(r.phi_deg, r.theta_deg)};
  return p.valid() ? p : core::CoilPose::missing();
}

// Poses per sample from a position file (any format PosStreamReader knows) or an AG500 .amp
// file (solved with the default solver options; samples that fail to solve are missing).
class PoseSweepReader {
 public:
  explicit PoseSweepReader(const std::string& path) {
    const protocol::SweepFormat f = protocol::detectFormat(path);
    if (f == protocol::SweepFormat::Ag500Amp) {
      protocol::AmpReadOptions ao;
      ao.allow_non_finite = true;
      amp_ = std::make_unique<protocol::AmpStreamReader>(path, f, ao);
      channels_ = amp_->header().channels;
      rate_hz_ = amp_->header().rate_hz;
      core::SolverOptions so;
      so.sample_rate_hz = rate_hz_;
      solver_ = std::make_unique<core::FrameSolver>(so, core::T6Polarity::New, channels_);
      values_.resize(static_cast<std::size_t>(channels_) * 6);
      summaries_.resize(channels_);
    } else if (protocol::isAmplitudeFormat(f)) {
      throw UsageError(path + ": AG50x amplitudes cannot be solved (AG501 geometry is not public); use its .pos");
    } else {
      pos_ = std::make_unique<protocol::PosStreamReader>(path, f);
      channels_ = pos_->header().channels;
      rate_hz_ = pos_->header().rate_hz;
      records_.resize(channels_);
    }
  }
  int channels() const { return channels_; }
  double rateHz() const { return rate_hz_; }
  bool solving() const { return amp_ != nullptr; }

  bool next(std::vector<core::CoilPose>& poses) {
    poses.resize(channels_);
    if (pos_) {
      if (!pos_->next(records_.data())) return false;
      for (int c = 0; c < channels_; ++c) poses[c] = coilPoseFromRecord(records_[c]);
      return true;
    }
    if (!amp_->next(values_.data())) return false;
    solver_->solveFrame(values_.data(), summaries_.data());
    for (int c = 0; c < channels_; ++c) {
      const core::SolveSummary& s = summaries_[c];
      poses[c] = core::hasPose(s.status) ? core::CoilPose{s.pose.p_mm, s.pose.axis} : core::CoilPose::missing();
    }
    return true;
  }

 private:
  std::unique_ptr<protocol::PosStreamReader> pos_;
  std::unique_ptr<protocol::AmpStreamReader> amp_;
  std::unique_ptr<core::FrameSolver> solver_;
  std::vector<protocol::PosRecord> records_;
  std::vector<float> values_;
  std::vector<core::SolveSummary> summaries_;
  int channels_ = 0;
  double rate_hz_ = 0;
};

// A 1-based channel option (0 = not given) checked against the sweep; returns 0-based or -1.
inline int channelOption(int one_based, int channels, const char* option) {
  if (one_based == 0) return -1;
  if (one_based < 1 || one_based > channels)
    throw UsageError(std::string(option) + " " + std::to_string(one_based) + ": the sweep has channels 1.." +
                     std::to_string(channels));
  return one_based - 1;
}

}  // namespace emalive::cli
