// `emalive convert IN OUT [--from FMT] [--to FMT]`: streams a recording from one of the field's
// formats into another (docs/formats.md). Formats come from the magic / extensions unless named.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "protocol/formats/sweep_header.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/convert_formats.hpp"

namespace emalive::cli {

void addConvertCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "convert", "convert between AG500/AG501 amp/pos, Carstens txt, EST_Track and BVH");
  sub->footer(
      "Formats: ag500-amp ag50x-amp ag500-pos ag50x-pos txt est est-ascii est-be bvh bvh-single.\n"
      "By extension: .amp (keeps the input's amp kind), .pos (ag500-pos from 12-channel AG500\n"
      "input, else ag50x-pos), .txt, .ema/.est (est), .bvh (bvh, one ROOT per coil).\n"
      "Amplitudes -> positions needs the solver: use 'emalive solve'. Positions in millimetres.");
  struct Args {
    std::string in, out, from, to, channels, names;
    double rate_hz = 0;
    int decimals = 2;
    bool allow_nan = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("IN", args->in, "input file")->required();
  sub->add_option("OUT", args->out, "output file (overwritten)")->required();
  sub->add_option("--from", args->from, "input format (default: by magic, then extension)");
  sub->add_option("--to", args->to, "output format (default: by extension)");
  sub->add_option("--rate", args->rate_hz, "sampling rate in Hz for inputs that store none (.txt: 250, AG500: 200)")
      ->check(CLI::Range(protocol::kMinSampleRateHz, protocol::kMaxSampleRateHz));
  sub->add_option("--channels", args->channels, "channels to keep, 1-based, e.g. 1-8 or 1,3,5");
  sub->add_option("--names", args->names, "sensor names of the output channels, e.g. TT,TB,TD (EST, BVH)");
  sub->add_option("--decimals", args->decimals, "digits after the point in .txt output (Carstens: 2)")
      ->check(CLI::Range(0, 9));
  sub->add_flag("--allow-nan", args->allow_nan, "accept NaN/Inf amplitudes (recordings with dead channels)");
  sub->callback([args] {
    ConvertOptions o;
    if (!args->from.empty()) o.from = parseSourceFormat(args->from);
    o.to = args->to;
    if (!o.to.empty()) parseTargetFormat(o.to);  // usage errors before any file is touched
    o.rate_hz = args->rate_hz;
    o.channels = args->channels;
    o.names = args->names;
    o.txt_decimals = args->decimals;
    o.allow_non_finite_amp = args->allow_nan;
    std::uint64_t n = convertFile(args->in, args->out, o);
    std::cerr << "emalive convert: wrote " << n << " samples to " << args->out << "\n";
  });
}

}  // namespace emalive::cli
