// `emalive animate IN.pos|IN.amp [--rig RIG.json] OUT.glb|OUTDIR/` (docs/animate.md): renders a
// session offline through the tongue/jaw rig. An .amp is solved first; positions are
// head-corrected as `solve --head-corrected` does; the rig is bound to the median of the first
// samples; frames (every sample, or decimated to --rate) go to one animated glTF binary or to a
// folder of per-frame PLY/OBJ files with a frames.csv index.
#include <CLI/CLI.hpp>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "protocol/formats/format_detect.hpp"
#include "server/cli/animate_output.hpp"
#include "server/cli/animate_rig.hpp"
#include "server/cli/animate_session.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace emalive::cli {

namespace {

struct AnimateArgs {
  std::string in, out, rig;
  SessionOptions session;
  AnimateRigOptions render;
  core::anim::MorphBasisOptions basis;
  bool no_head_correction = false;
  bool obj = false;
};

bool endsWith(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  for (std::size_t i = 0; i < tail.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i]) return false;
  return true;
}

void runAnimate(AnimateArgs a) {
  const auto start = std::chrono::steady_clock::now();
  if (a.out.empty()) throw UsageError("OUT: expected a .glb file or a folder (ending in /)");
  const bool glb = endsWith(a.out, ".glb");
  const bool folder = !glb && (a.out.back() == '/' || std::filesystem::is_directory(a.out));
  if (!glb && !folder)
    throw UsageError("OUT " + a.out + ": expected a .glb file or a folder (ending in /) for a PLY/OBJ sequence");
  if (glb && a.obj) throw UsageError("--obj applies to a folder output (OUTDIR/), not to " + a.out);
  if (!std::filesystem::exists(a.in)) throw DataError(a.in + ": no such file");
  a.session.head_correct = !a.no_head_correction;

  AnimateRig rig(a.rig);
  SessionCoils coils;
  {
    ProgressBar bar(std::string("animate: ") + (protocol::detectFormat(a.in) == protocol::SweepFormat::Ag500Amp ? "solve" : "read"),
                    headerSampleCount(a.in));
    coils = loadSessionCoils(a.in, rig.sensors(), a.session, &bar);
    bar.finish();
  }
  const std::uint64_t samples = coils.samples.size();
  const double rate = coils.rate_hz;
  std::string mapping;
  for (std::size_t s = 0; s < coils.rig_sensors.size(); ++s)
    mapping += (s ? ", " : "") + coils.rig_sensors[s] + "=" + (coils.sources[s].empty() ? "-" : coils.sources[s]);
  const std::uint64_t unfitted = coils.head_unfitted;
  const bool head = a.session.head_correct;
  rig.prepare(std::move(coils), a.render);

  std::uint64_t bytes = 0;
  GlbOutputSummary basis;
  {
    ProgressBar bar("animate: write", glb ? 3 * rig.frameCount() : rig.frameCount());
    if (glb) {
      basis = writeAnimationGlb(rig, a.out, a.basis, &bar);
      bytes = basis.bytes;
    } else {
      bytes = writeAnimationSequence(rig, a.out, a.obj ? protocol::SequenceFormat::Obj : protocol::SequenceFormat::Ply, &bar);
    }
    bar.finish();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "emalive animate: " << samples << " samples at " << rate << " Hz -> " << rig.frameCount()
            << " frames at " << rig.frameRateHz() << " Hz (" << rig.frameTime(rig.frameCount() - 1) << " s) -> "
            << a.out << " (" << bytes << " bytes) in " << seconds << " s\n"
            << "  rig " << rig.rigName() << "; sensors " << mapping << "; "
            << (head ? "head-corrected" + (unfitted ? " (" + std::to_string(unfitted) + " samples without a head fit hold)" : std::string())
                     : std::string("not head-corrected"))
            << "; " << rig.jawNote() << "\n";
  if (glb) {
    std::cerr << "  morph basis: mean + " << basis.components << " components, worst vertex error " << basis.max_error_mm
              << " mm (bound " << a.basis.max_error << " mm), " << basis.passes << " passes over the frames\n";
    // Never silently worse than asked: the file is written, but the user is told.
    if (!basis.meets_bound)
      std::cerr << "emalive animate: warning: " << a.basis.max_components << " components (--max-components) leave a worst vertex error of "
                << basis.max_error_mm << " mm, above --max-error-mm " << a.basis.max_error << "\n";
  }
}

}  // namespace

void addAnimateCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("animate", "render a session through the tongue and jaw rig");
  sub->footer(
      "IN: any position file (.pos AG500/AG50x, .txt, .ema, .bvh) or AG500 .amp (solved first).\n"
      "Positions are head-corrected like 'solve --head-corrected' (--layout, --head-frame), the rig\n"
      "is bound to the median of --bind-samples samples from --bind-from, the jaw hinge is fitted\n"
      "from the session's jaw path. OUT.glb: one animated glTF 2.0 binary (metres; tongue morph\n"
      "targets: the mean and a PCA basis within --max-error-mm; mandible and maxilla nodes). OUTDIR/: tongue_NNNNNN.ply (or .obj\n"
      "with --obj) per frame, maxilla/mandible at rest, frames.csv (time stamps, jaw transform).\n"
      "Rig sensors map to session sensors by name; --map T1=TT,T2=TD,T3=TB,jaw=- renames them\n"
      "(- holds a rig sensor at its bind position). See docs/animate.md.");
  auto a = std::make_shared<AnimateArgs>();
  sub->add_option("IN", a->in, "session: position file or AG500 .amp")->required();
  sub->add_option("OUT", a->out, "OUT.glb, or OUTDIR/ for a per-frame mesh sequence")->required();
  sub->add_option("--rig", a->rig, "rig file (default: config/rigs/mngu0.json, the demo rig)");
  sub->add_option("--map", a->session.map, "rig sensor to session sensor, RIG=SESSION or RIG=- (comma-separated)")
      ->delimiter(',');
  sub->add_option("--rate", a->render.rate_hz,
                  "output frames per second (every k-th sample, k = round(input rate / HZ)); 0: every sample")
      ->default_val(50)
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--sample-rate", a->session.sample_rate_hz, "input sampling rate in Hz (default: the file's; .amp: 200)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--bind-samples", a->render.bind_samples, "bind pose: median of this many samples")
      ->default_val(20)
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--bind-from", a->render.bind_from, "first sample of the bind pose (0-based)")->default_val(0);
  sub->add_option("--layout", a->session.layout,
                  "sensor layout NAME|FILE.json (names and reference coils; default: layout.json beside IN, else mngu0)");
  sub->add_option("--head-frame", a->session.head_frame, "HEADFRAME.json from 'emalive biteplate'");
  sub->add_flag("--no-head-correction", a->no_head_correction, "use positions as they are (already in the head frame)");
  sub->add_flag("--no-hinge-fit", [a](std::int64_t n) { a->render.fit_hinge = n == 0; },
                "use the rig file's jaw hinge instead of fitting one to the session's jaw path");
  sub->add_flag("--obj", a->obj, "OUTDIR/: write OBJ files instead of binary PLY");
  sub->add_option("--max-error-mm", a->basis.max_error,
                  "OUT.glb: worst tongue vertex error the morph basis may leave (mm, any frame)")
      ->default_val(0.05)
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-components", a->basis.max_components, "OUT.glb: cap on the morph basis's components")
      ->default_val(128)
      ->check(CLI::Range(1, 1024));
  sub->callback([a] {
    if (a->no_head_correction && !a->session.head_frame.empty())
      throw UsageError("--head-frame and --no-head-correction exclude each other");
    runAnimate(*a);
  });
}

}  // namespace emalive::cli
