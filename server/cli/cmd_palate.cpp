// `emalive palate SWEEP.pos --sensor N --out PALATE.json`: the palate midline contour from a
// sweep in which sensor N is drawn along the palate, in the head frame (docs/head-frame.md).
// Head frame: --head-frame HEADFRAME.json (from `emalive biteplate`), else the reference rule
// applied to the sweep's first sample with all reference coils present.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/head_tracker.hpp"
#include "server/core/solve/palate_json.hpp"

namespace emalive::cli {

namespace {

struct PalateArgs {
  std::string sweep, out, layout, head_frame;
  int sensor = 0;
  core::PalateOptions options;
};

void run(const PalateArgs& a) {
  PoseSweepReader reader(a.sweep);
  const int sensor = channelOption(a.sensor, reader.channels(), "--sensor");
  std::optional<core::HeadTracker> tracker;
  core::SensorLayout layout;
  if (!a.head_frame.empty()) {
    core::HeadFrame f = core::headFrameFromJson(protocol::readWholeFile(a.head_frame), a.head_frame);
    for (const auto& r : f.references)
      if (r.channel >= reader.channels())
        throw UsageError(a.head_frame + ": reference channel " + std::to_string(r.channel + 1) + " is not in " + a.sweep);
    tracker.emplace(f);
  } else {
    layout = layoutForSweep(a.layout, a.sweep);
    if (layout.channelCount() > reader.channels())
      throw UsageError(a.sweep + " has " + std::to_string(reader.channels()) + " channels, fewer than the " +
                       std::to_string(layout.channelCount()) + " of layout '" + layout.name + "'");
    if (layout.referenceChannels().empty()) throw UsageError("layout '" + layout.name + "' names no reference coil");
  }
  if (tracker) {
    for (const auto& r : tracker->frame().references)
      if (r.channel == sensor) throw UsageError("--sensor " + std::to_string(a.sensor) + " is a reference coil");
  } else if (sensor < layout.channelCount() && core::isReferenceRole(layout.channels[sensor].role)) {
    throw UsageError("--sensor " + std::to_string(a.sensor) + " is a reference coil in the layout");
  }

  core::PalateTraceAccumulator acc(a.options);
  std::vector<core::CoilPose> poses;
  int unfit = 0;
  while (reader.next(poses)) {
    if (!tracker) {
      // The reference rule on the first sample with every reference coil present.
      auto f = core::headFrameFromReferences(layout, poses);
      if (!f || f->references.size() != layout.referenceChannels().size()) {
        ++unfit;
        continue;
      }
      tracker.emplace(*f);
    }
    const core::HeadFit fit = tracker->fit(poses);
    if (!fit.ok) ++unfit;
    acc.add(core::HeadTracker::toHead(fit, poses[sensor]).pos_mm);
  }
  std::string why;
  auto contour = acc.finish(&why);
  if (!contour) throw DataError(a.sweep + ": " + why);
  core::PalateFile file;
  file.contour = *contour;
  file.options = a.options;
  file.head_frame = tracker->frame().definition == "first_sample" ? "reference_rule" : tracker->frame().definition;
  if (file.head_frame.empty()) file.head_frame = "reference_rule";
  file.source = a.sweep;
  file.sensor = a.sensor;
  writeTextFile(a.out, core::palateToJson(file));
  std::cerr << "emalive palate: " << contour->points_mm.size() << " points over " << contour->length_mm
            << " mm (x " << contour->x_min_mm << " .. " << contour->x_max_mm << " mm) from " << contour->samples_used
            << " samples (" << contour->samples_skipped << " without a pose, " << unfit
            << " without a head fit) -> " << a.out << "\n";
}

}  // namespace

void addPalateCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("palate", "palate contour (head frame) from a palate-trace sweep");
  sub->footer(
      "The contour is the upper envelope of the trace in x bins, smoothed by local linear regression\n"
      "and resampled at equal arc length, anterior to posterior (docs/head-frame.md).");
  auto a = std::make_shared<PalateArgs>();
  sub->add_option("SWEEP", a->sweep, "palate-trace sweep: any position file, or an AG500 .amp (solved)")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--sensor", a->sensor, "channel drawn along the palate (1-based)")->required();
  sub->add_option("--out", a->out, "PALATE.json to write")->required();
  sub->add_option("--head-frame", a->head_frame, "HEADFRAME.json from 'emalive biteplate'")->check(CLI::ExistingFile);
  sub->add_option("--layout", a->layout, "sensor layout NAME or FILE.json (default: layout.json beside SWEEP)");
  sub->add_option("--bin-mm", a->options.bin_mm, "envelope bin width along x (default 1)")->check(CLI::PositiveNumber);
  sub->add_option("--smooth-mm", a->options.smooth_mm, "Gaussian smoothing width (default 1.5; 0 = none)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--spacing-mm", a->options.spacing_mm, "output point spacing (default 1)")->check(CLI::PositiveNumber);
  sub->callback([a] { run(*a); });
}

}  // namespace emalive::cli
