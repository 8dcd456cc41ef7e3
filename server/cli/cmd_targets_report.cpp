// `emalive targets-report LOG [--csv]`: per-target trials, hits, scores and times to hit from a
// biofeedback log (NNNN.targets.jsonl, docs/biofeedback.md).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "protocol/read_file.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/targets_report.hpp"

namespace emalive::cli {

void addTargetsReportCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("targets-report", "summarise a biofeedback log (NNNN.targets.jsonl) per target");
  sub->footer(
      "Columns: target, trials (trial_end events), hits, hit_rate, entries (enter events),\n"
      "mean_score and mean_peak (over the trials), mean time to hit (over the hits). Without a\n"
      "sequence there are no trials and hits counts the hit events.");
  struct Args {
    std::string log;
    bool csv = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("LOG", args->log, "the NNNN.targets.jsonl beside a recording")->required();
  sub->add_flag("--csv", args->csv, "print CSV instead of a table");
  sub->callback([args] {
    std::string text;
    try {
      text = protocol::readWholeFile(args->log, "a readable targets log");
    } catch (const std::exception& e) {
      throw DataError(e.what());
    }
    const auto rows = summariseTargetLog(text, args->log);
    std::cout << (args->csv ? targetReportCsv(rows) : targetReportText(rows));
  });
}

}  // namespace emalive::cli
