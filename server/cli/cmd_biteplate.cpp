// `emalive biteplate SWEEP.pos|SWEEP.amp --out HEADFRAME.json`: the occlusal-plane head frame
// from a bite-plate recording, expressed relative to the reference coils (docs/head-frame.md).
// Plate channels come from the layout's biteplate_* roles or --front/--left/--right; the layout
// from --layout or layout.json beside the sweep. An AG500 .amp sweep is solved first.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/solve/biteplate_frame.hpp"
#include "server/core/solve/head_frame_json.hpp"

namespace emalive::cli {

namespace {

struct BiteplateArgs {
  std::string sweep, out, layout, origin = "front";
  int front = 0, left = 0, right = 0;
  double flag_mm = 1.5;
};

void run(const BiteplateArgs& a) {
  core::SensorLayout layout = layoutForSweep(a.layout, a.sweep);
  PoseSweepReader reader(a.sweep);
  if (layout.channelCount() > reader.channels())
    throw UsageError(a.sweep + " has " + std::to_string(reader.channels()) + " channels, fewer than the " +
                     std::to_string(layout.channelCount()) + " of layout '" + layout.name + "'");
  core::BitePlateChannels ch = core::bitePlateChannelsFromLayout(layout);
  if (int c = channelOption(a.front, reader.channels(), "--front"); c >= 0) ch.front = c;
  if (int c = channelOption(a.left, reader.channels(), "--left"); c >= 0) ch.left = c;
  if (int c = channelOption(a.right, reader.channels(), "--right"); c >= 0) ch.right = c;
  if (ch.front < 0 || ch.left < 0 || ch.right < 0)
    throw UsageError("bite-plate channels unknown: give --front, --left and --right (or biteplate_* roles in the layout)");
  if (ch.front == ch.left || ch.front == ch.right || ch.left == ch.right)
    throw UsageError("--front, --left and --right must be three different channels");
  for (int c : {ch.front, ch.left, ch.right})
    if (c < layout.channelCount() && core::isReferenceRole(layout.channels[c].role))
      throw UsageError("channel " + std::to_string(c + 1) + " is a reference coil in the layout, not a plate sensor");
  if (layout.referenceChannels().empty()) throw UsageError("layout '" + layout.name + "' names no reference coil");
  core::BitePlateOrigin origin;
  if (a.origin == "front") origin = core::BitePlateOrigin::Front;
  else if (a.origin == "upper-incisor") origin = core::BitePlateOrigin::UpperIncisor;
  else throw UsageError("--origin must be front or upper-incisor, not '" + a.origin + "'");

  core::HeadFitOptions fo;
  fo.flag_position_mm = a.flag_mm;
  core::BitePlateAccumulator acc(layout, ch, origin, fo);
  std::vector<core::CoilPose> poses;
  while (reader.next(poses)) acc.add(poses);
  std::string why;
  auto frame = acc.finish(&why);
  if (!frame) throw DataError(a.sweep + ": " + why);
  frame->source = a.sweep;
  const core::BitePlateQuality& q = acc.quality();
  nlohmann::ordered_json qj;
  qj["samples_used"] = q.samples_used;
  qj["samples_skipped"] = q.samples_skipped;
  qj["plate_spread_mm"] = q.plate_spread_mm;
  qj["plate_width_mm"] = q.plate_width_mm;
  qj["plate_length_mm"] = q.plate_length_mm;
  qj["mean_reference_residual_mm"] = q.mean_ref_residual_mm;
  qj["max_reference_residual_mm"] = q.max_ref_residual_mm;
  qj["solved_from_amplitudes"] = reader.solving();
  writeTextFile(a.out, core::headFrameToJson(*frame, qj.dump()));
  std::cerr << "emalive biteplate: head frame from " << q.samples_used << " samples (" << q.samples_skipped
            << " skipped), plate " << q.plate_width_mm << " x " << q.plate_length_mm << " mm, spread "
            << q.plate_spread_mm << " mm, reference residual " << q.mean_ref_residual_mm << " mm -> " << a.out << "\n";
  if (q.plate_spread_mm > 1.0)
    std::cerr << "emalive biteplate: warning: the plate moved relative to the reference coils (spread "
              << q.plate_spread_mm << " mm)\n";
}

}  // namespace

void addBiteplateCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("biteplate", "head frame (occlusal plane) from a bite-plate sweep");
  sub->footer(
      "Origin at the front plate sensor (or the upper-incisor reference coil), x anterior along the\n"
      "midline, z normal to the plate, up, y left. The JSON holds the reference coils' poses in that\n"
      "frame; 'emalive palate --head-frame' and later sweeps use it (docs/head-frame.md).");
  auto a = std::make_shared<BiteplateArgs>();
  sub->add_option("SWEEP", a->sweep, "bite-plate sweep: any position file, or an AG500 .amp (solved)")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "HEADFRAME.json to write")->required();
  sub->add_option("--layout", a->layout, "sensor layout NAME or FILE.json (default: layout.json beside SWEEP)");
  sub->add_option("--front", a->front, "channel of the front plate sensor (1-based; default: layout role)");
  sub->add_option("--left", a->left, "channel of the back-left plate sensor");
  sub->add_option("--right", a->right, "channel of the back-right plate sensor");
  sub->add_option("--origin", a->origin, "front (default) or upper-incisor");
  sub->add_option("--flag-mm", a->flag_mm, "reference coil drift that excludes it from a sample's fit (default 1.5)")
      ->check(CLI::PositiveNumber);
  sub->callback([a] { run(*a); });
}

}  // namespace emalive::cli
