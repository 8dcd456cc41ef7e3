#include "server/cli/head_correct.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <vector>

#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/solve/head_frame.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/head_tracker.hpp"

namespace emalive::cli {

namespace {

core::SensorLayout layoutFor(const HeadCorrectOptions& options, const std::string& in_pos) {
  if (!options.layout.empty()) return loadLayout(options.layout);
  const std::string& sweep = options.sweep.empty() ? in_pos : options.sweep;
  const auto beside = std::filesystem::path(sweep).parent_path() / "layout.json";
  return loadLayout(std::filesystem::exists(beside) ? beside.string() : "mngu0");
}

// The head frame: the bite-plate file when given, else the reference rule on the first sample
// whose reference coils all have a pose.
core::HeadFrame headFrameFor(const HeadCorrectOptions& options, const core::SensorLayout& layout,
                             const std::string& in_pos) {
  if (!options.head_frame.empty())
    return core::headFrameFromJson(protocol::readWholeFile(options.head_frame), options.head_frame);
  protocol::PosStreamReader reader(in_pos);
  std::vector<protocol::PosRecord> records(reader.header().channels);
  std::vector<core::CoilPose> poses(records.size());
  std::string why = "the file has no samples";
  while (reader.next(records.data())) {
    for (std::size_t c = 0; c < records.size(); ++c) poses[c] = coilPoseFromRecord(records[c]);
    if (auto frame = core::headFrameFromReferences(layout, poses, -1, &why)) return *frame;
  }
  throw DataError(in_pos + ": no sample has every reference coil of the layout solved (" + why +
                  "); head correction is impossible");
}

protocol::PosRecord toRecord(const core::CoilPose& p, const protocol::PosRecord& original) {
  protocol::PosRecord r = original;
  const auto angles = core::anglesFromAxis_deg(p.axis);
  r.x_mm = static_cast<float>(p.pos_mm.x());
  r.y_mm = static_cast<float>(p.pos_mm.y());
  r.z_mm = static_cast<float>(p.pos_mm.z());
  r.phi_deg = static_cast<float>(angles.phi_deg);
  r.theta_deg = static_cast<float>(angles.theta_deg);
  return r;
}

}  // namespace

void writeHeadCorrected(const std::string& in_pos, const std::string& out_pos, const HeadCorrectOptions& options) {
  const core::SensorLayout layout = layoutFor(options, in_pos);
  const core::HeadTracker tracker(headFrameFor(options, layout, in_pos));

  protocol::PosStreamReader reader(in_pos);
  const int channels = reader.header().channels;
  protocol::PosStreamWriter writer(out_pos, reader.header());
  std::vector<protocol::PosRecord> in(channels), out(channels);
  std::vector<core::CoilPose> poses(channels);
  std::vector<double> residuals;
  std::ofstream report(out_pos + ".headfit.tsv");
  report << "sample\tfitted\tresidual_mm\tmax_residual_mm\treferences_used\tflagged\n";
  std::uint64_t samples = 0, unfitted = 0, flagged = 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  while (reader.next(in.data())) {
    ++samples;
    for (int c = 0; c < channels; ++c) poses[c] = coilPoseFromRecord(in[c]);
    const core::HeadFit fit = tracker.fit(poses);
    if (fit.flagged != 0) ++flagged;
    std::string flagged_names;
    for (std::size_t k = 0; k < tracker.frame().references.size(); ++k)
      if (fit.flagged >> k & 1u) flagged_names += (flagged_names.empty() ? "" : ",") + tracker.frame().references[k].name;
    report << samples - 1 << '\t' << (fit.ok ? 1 : 0) << '\t' << fit.residual_mm << '\t' << fit.max_residual_mm << '\t'
           << fit.used << '\t' << (flagged_names.empty() ? "-" : flagged_names) << '\n';
    if (fit.ok) residuals.push_back(fit.residual_mm);
    else ++unfitted;
    for (int c = 0; c < channels; ++c) {
      const core::CoilPose head = core::HeadTracker::toHead(fit, poses[c]);
      if (head.valid()) {
        out[c] = toRecord(head, in[c]);
      } else {
        out[c] = in[c];
        out[c].x_mm = out[c].y_mm = out[c].z_mm = out[c].phi_deg = out[c].theta_deg = nan;
        if (!fit.ok && poses[c].valid()) out[c].extra = 0;  // had a pose, but no head frame
      }
    }
    writer.write(out.data());
  }
  writer.close();
  report.close();
  if (!report) throw DataError("cannot write " + out_pos + ".headfit.tsv");

  double median = std::numeric_limits<double>::quiet_NaN(), worst = median;
  if (!residuals.empty()) {
    std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
    median = residuals[residuals.size() / 2];
    worst = *std::max_element(residuals.begin(), residuals.end());
  }
  std::cerr << "emalive solve: head-corrected " << samples - unfitted << " of " << samples << " samples -> "
            << out_pos << "; reference fit residual median " << median << " mm, max " << worst << " mm; "
            << flagged << " samples with a drifting reference coil\n";
}

}  // namespace emalive::cli
