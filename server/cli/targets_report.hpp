#pragma once
// `emalive targets-report`: the per-target summary of a biofeedback log (NNNN.targets.jsonl,
// docs/biofeedback.md). Pure: text in, rows out, so tests check the figures directly.
#include <string>
#include <vector>

namespace emalive::cli {

struct TargetSummary {
  std::string target;
  int trials = 0;           // trial_end events (0 without a sequence)
  int hits = 0;             // trials with a hit; for a target without trials, its hit events
  int entries = 0;          // enter events
  double mean_score = 0;    // over the trials (NaN without any)
  double mean_peak = 0;     // over the trials (NaN without any)
  double mean_time_to_hit_s = 0;  // over the trials with a hit (NaN without any)
};

// Targets in the order they first appear. Throws DataError naming `origin`:LINE for a line that
// is not a JSON object with a "type".
std::vector<TargetSummary> summariseTargetLog(const std::string& text, const std::string& origin);
std::string targetReportText(const std::vector<TargetSummary>& rows);
std::string targetReportCsv(const std::vector<TargetSummary>& rows);

}  // namespace emalive::cli
