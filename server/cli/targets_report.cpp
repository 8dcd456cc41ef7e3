#include "server/cli/targets_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "server/cli/cli_support.hpp"

namespace emalive::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Sums {
  double score = 0, peak = 0, time_to_hit = 0;
  int timed_hits = 0;
  int free_hits = 0;  // hit events outside a sequence's trials
};

std::string fixed(double x, const char* format) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

}  // namespace

std::vector<TargetSummary> summariseTargetLog(const std::string& text, const std::string& origin) {
  std::vector<TargetSummary> rows;
  std::vector<Sums> sums;
  std::map<std::string, std::size_t> index;
  auto row = [&](const std::string& name) -> std::size_t {
    auto it = index.find(name);
    if (it != index.end()) return it->second;
    index[name] = rows.size();
    rows.push_back({});
    rows.back().target = name;
    sums.push_back({});
    return rows.size() - 1;
  };
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("type") || !j["type"].is_string())
      throw DataError(origin + ":" + std::to_string(number) + ": expected a JSON object with a \"type\" (a targets log line)");
    if (j["type"] == "target_set") {
      // The targets of a set appear in the report even before (or without) any event.
      if (j.contains("set") && j["set"].is_object() && j["set"].contains("targets") && j["set"]["targets"].is_array())
        for (const auto& t : j["set"]["targets"])
          if (t.is_object() && t.contains("name") && t["name"].is_string()) row(t["name"].get<std::string>());
      continue;
    }
    if (j["type"] != "target_event" || !j.contains("target") || !j["target"].is_string()) continue;
    const std::string event = j.value("event", "");
    const std::size_t r = row(j["target"].get<std::string>());
    if (event == "enter") ++rows[r].entries;
    if (event == "trial_end") {
      ++rows[r].trials;
      const bool hit = j.value("hit", false);
      if (hit) ++rows[r].hits;
      sums[r].score += j.value("score", 0.0);
      sums[r].peak += j.value("peak_score", 0.0);
      if (hit && j.contains("time_to_hit_s") && j["time_to_hit_s"].is_number()) {
        sums[r].time_to_hit += j["time_to_hit_s"].get<double>();
        ++sums[r].timed_hits;
      }
    }
    if (event == "hit" && !j.contains("trial")) ++sums[r].free_hits;
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int n = rows[r].trials;
    // A target with trials is judged by them; one only practised freely, by its hit events.
    if (n == 0) rows[r].hits = sums[r].free_hits;
    rows[r].mean_score = n ? sums[r].score / n : kNaN;
    rows[r].mean_peak = n ? sums[r].peak / n : kNaN;
    rows[r].mean_time_to_hit_s = sums[r].timed_hits ? sums[r].time_to_hit / sums[r].timed_hits : kNaN;
  }
  return rows;
}

std::string targetReportText(const std::vector<TargetSummary>& rows) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-20s %7s %5s %8s %8s %10s %9s %8s\n", "target", "trials", "hits", "hit_rate",
                "entries", "mean_score", "mean_peak", "mean_tth");
  out += buf;
  for (const TargetSummary& r : rows) {
    const double rate = r.trials ? double(r.hits) / r.trials : kNaN;
    std::snprintf(buf, sizeof buf, "%-20s %7d %5d %8s %8d %10s %9s %8s\n", r.target.c_str(), r.trials, r.hits,
                  fixed(rate, "%.2f").c_str(), r.entries, fixed(r.mean_score, "%.3f").c_str(),
                  fixed(r.mean_peak, "%.3f").c_str(), (fixed(r.mean_time_to_hit_s, "%.3f") + (std::isfinite(r.mean_time_to_hit_s) ? " s" : "")).c_str());
    out += buf;
  }
  return out;
}

std::string targetReportCsv(const std::vector<TargetSummary>& rows) {
  std::string out = "target,trials,hits,hit_rate,entries,mean_score,mean_peak,mean_time_to_hit_s\n";
  auto num = [](double x) { return std::isfinite(x) ? fixed(x, "%.6g") : std::string(); };
  for (const TargetSummary& r : rows) {
    std::string name = r.target;
    if (name.find_first_of(",\"\n") != std::string::npos) {  // RFC 4180 quoting
      std::string q = "\"";
      for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      name = q + "\"";
    }
    out += name + "," + std::to_string(r.trials) + "," + std::to_string(r.hits) + "," +
           num(r.trials ? double(r.hits) / r.trials : kNaN) + "," + std::to_string(r.entries) + "," + num(r.mean_score) +
           "," + num(r.mean_peak) + "," + num(r.mean_time_to_hit_s) + "\n";
  }
  return out;
}

}  // namespace emalive::cli
