// `emalive info FILE [--json]`: format, channels, rate_hz, samples, duration_s, then the file's
// header keys, as "key: value" lines or one JSON object.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "protocol/formats/sweep_header.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/convert_info.hpp"

namespace emalive::cli {

void addInfoCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("info", "print a file's format, channels, rate, samples and header keys");
  sub->footer(
      "Lines: format, channels, rate_hz, samples, duration_s, [transmitters], [channel_names],\n"
      "then the file's header keys in file order. --json prints one object with the same fields\n"
      "and the header keys under \"header\".");
  struct Args {
    std::string file, from;
    double rate_hz = 0;
    bool json = false, allow_nan = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("FILE", args->file, "file to describe")->required();
  sub->add_flag("--json", args->json, "print a JSON object");
  sub->add_option("--from", args->from, "format (default: by magic, then extension)");
  sub->add_option("--rate", args->rate_hz, "rate in Hz for files that store none")
      ->check(CLI::Range(protocol::kMinSampleRateHz, protocol::kMaxSampleRateHz));
  sub->add_flag("--allow-nan", args->allow_nan, "accept NaN/Inf amplitudes when counting samples");
  sub->callback([args] {
    FileInfo info = describeFile(args->file, args->from, args->rate_hz, args->allow_nan);
    std::cout << (args->json ? infoJson(info).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n" : infoText(info));
  });
}

}  // namespace emalive::cli
