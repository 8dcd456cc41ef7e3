// `emalive solve IN.amp OUT.pos [--config FILE] [--threads N] [--rate HZ] [--head-corrected OUT2.pos]`:
// solves every channel's pose per sample from AG500 amplitudes and writes an AG500 .pos with
// the solver's rms and a status code in "extra" (docs/solver.md).
//
// Threads: the file is processed in blocks of frames; within a block each thread runs a fixed
// set of channels (channel c on thread c mod N) through its own tracker, so every channel sees
// its samples in order and the output is byte-identical for any thread count.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <limits>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "protocol/formats/sweep_header.hpp"
#include "protocol/calibration/tapad_ini.hpp"
#include "protocol/format_error.hpp"
#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/convert_formats.hpp"
#include "server/cli/head_correct.hpp"
#include "server/cli/progress_bar.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "protocol/read_file.hpp"

namespace emalive::cli {

namespace {

using protocol::FormatError;

struct SolveConfig {
  core::SolverOptions options;
  core::T6Polarity polarity = core::T6Polarity::New;
  bool rate_given = false;
  std::vector<core::Vec6> cf = std::vector<core::Vec6>(core::kAg500Channels, core::Vec6::Ones());
};

// The "extra" status code of each .pos record (docs/solver.md).
float statusCode(core::SolveStatus s) {
  switch (s) {
    case core::SolveStatus::Converged: return 1;
    case core::SolveStatus::Recovered: return 2;
    case core::SolveStatus::Uncertain: return 3;
    case core::SolveStatus::Failed: return 0;
    case core::SolveStatus::MissingInput: return -1;
  }
  return 0;
}

core::Vec6 effectiveFactors(const protocol::TapadCalibration& cal) {
  const auto f = cal.effectiveFactors();
  core::Vec6 v;
  for (int t = 0; t < 6; ++t) v[t] = f[t];
  return v;
}

// Applies the "solver" object: every key must name a SolverOptions field.
void applySolverOptions(const nlohmann::json& j, core::SolverOptions& o, const std::string& file) {
  struct Field {
    const char* name;
    double* d;
    int* i;
    bool* b;
  };
  const Field fields[] = {
      {"max_iterations", nullptr, &o.max_iterations, nullptr},
      {"step_tolerance_mm", &o.step_tolerance_mm, nullptr, nullptr},
      {"step_tolerance_rad", &o.step_tolerance_rad, nullptr, nullptr},
      {"initial_damping", &o.initial_damping, nullptr, nullptr},
      {"sample_rate_hz", &o.sample_rate_hz, nullptr, nullptr},
      {"predict_constant_velocity", nullptr, nullptr, &o.predict_constant_velocity},
      {"rms_check", &o.rms_check, nullptr, nullptr},
      {"rms_check_floor", &o.rms_check_floor, nullptr, nullptr},
      {"rms_check_factor", &o.rms_check_factor, nullptr, nullptr},
      {"rms_fail", &o.rms_fail, nullptr, nullptr},
      {"rms_start", &o.rms_start, nullptr, nullptr},
      {"max_speed_mm_per_s", &o.max_speed_mm_per_s, nullptr, nullptr},
      {"jump_margin_mm", &o.jump_margin_mm, nullptr, nullptr},
      {"rms_near_ratio", &o.rms_near_ratio, nullptr, nullptr},
      {"rms_near_abs", &o.rms_near_abs, nullptr, nullptr},
      {"ambiguity_distance_mm", &o.ambiguity_distance_mm, nullptr, nullptr},
      {"ambiguity_window", nullptr, &o.ambiguity_window, nullptr},
      {"max_gap_samples", nullptr, &o.max_gap_samples, nullptr},
      {"periodic_check_interval", nullptr, &o.periodic_check_interval, nullptr},
      {"search_backoff_after", nullptr, &o.search_backoff_after, nullptr},
      {"search_backoff_max_interval", nullptr, &o.search_backoff_max_interval, nullptr},
      {"noise_digits", &o.noise_digits, nullptr, nullptr},
      {"max_position_sigma_mm", &o.max_position_sigma_mm, nullptr, nullptr},
      {"check_position_sigma_mm", &o.check_position_sigma_mm, nullptr, nullptr},
      {"dead_amplitude", &o.dead_amplitude, nullptr, nullptr},
      {"saturation_amplitude", &o.saturation_amplitude, nullptr, nullptr},
      {"volume_radius_mm", &o.volume_radius_mm, nullptr, nullptr},
      {"grid_spacing_mm", &o.grid_spacing_mm, nullptr, nullptr},
      {"global_candidates", nullptr, &o.global_candidates, nullptr},
      {"probe_distance_mm", &o.probe_distance_mm, nullptr, nullptr},
      {"max_radius_mm", &o.max_radius_mm, nullptr, nullptr},
  };
  if (!j.is_object()) throw FormatError::inFile(file, "\"solver\": an object of solver options", j.dump());
  for (auto it = j.begin(); it != j.end(); ++it) {
    const Field* f = nullptr;
    for (const Field& c : fields)
      if (it.key() == c.name) f = &c;
    if (!f) throw FormatError::inFile(file, "a solver option name (see docs/solver.md)", "\"solver\": \"" + it.key() + "\"");
    const std::string where = "\"solver\": \"" + it.key() + "\" = " + it.value().dump();
    if (f->b) {
      if (!it.value().is_boolean()) throw FormatError::inFile(file, "true or false", where);
      *f->b = it.value().get<bool>();
    } else if (f->i) {
      // In int range before the narrowing (2^32 + 1 must not wrap to 1).
      if (!it.value().is_number_integer() || it.value().get<std::int64_t>() < std::numeric_limits<int>::min() ||
          it.value().get<std::int64_t>() > std::numeric_limits<int>::max())
        throw FormatError::inFile(file, "an integer", where);
      *f->i = static_cast<int>(it.value().get<std::int64_t>());
    } else {
      if (!it.value().is_number()) throw FormatError::inFile(file, "a number", where);
      *f->d = it.value().get<double>();
    }
  }
}

SolveConfig readConfig(const std::string& path) {
  SolveConfig cfg;
  if (path.empty()) return cfg;
  const std::string text = protocol::readWholeFile(path, "a readable JSON file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError::atOffset(path, e.byte, "valid JSON", e.what());
  } catch (const nlohmann::json::exception& e) {  // out_of_range: a number too large for a double
    throw FormatError::inFile(path, "valid JSON", e.what());
  }
  if (!j.is_object()) throw FormatError::inFile(path, "a JSON object", j.dump());
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& p) { return std::filesystem::path(p).is_absolute() ? p : (base / p).string(); };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "polarity") {
      if (v == "new") {
        cfg.polarity = core::T6Polarity::New;
      } else if (v == "old") {
        cfg.polarity = core::T6Polarity::Old;
      } else {
        throw FormatError::inFile(path, "\"polarity\": \"new\" or \"old\" (T6 axis sign)", v.dump());
      }
    } else if (key == "solver") {
      applySolverOptions(v, cfg.options, path);
      if (v.contains("sample_rate_hz")) cfg.rate_given = true;
    } else if (key == "calibration_dir") {
      // Carstens layout: DIR/channelN/ag500.ini, channels without a file keep factors 1.
      if (!v.is_string()) throw FormatError::inFile(path, "\"calibration_dir\": a folder name", v.dump());
      for (int c = 0; c < core::kAg500Channels; ++c) {
        const auto ini = std::filesystem::path(resolve(v.get<std::string>())) / ("channel" + std::to_string(c + 1)) / "ag500.ini";
        if (std::filesystem::exists(ini)) cfg.cf[c] = effectiveFactors(protocol::readTapadIni(ini.string()));
      }
    } else if (key == "calibration") {
      if (!v.is_array()) throw FormatError::inFile(path, "\"calibration\": an array of per-channel entries", v.dump());
      for (const auto& e : v) {
        if (!e.is_object() || !e.contains("channel") || !e["channel"].is_number_integer())
          throw FormatError::inFile(path, "a calibration entry {\"channel\": 1..12, \"ini\" or \"factors\"}", e.dump());
        const std::int64_t c64 = e["channel"].get<std::int64_t>();
        if (c64 < 1 || c64 > core::kAg500Channels) throw FormatError::inFile(path, "\"channel\" in 1..12", e.dump());
        const int c = static_cast<int>(c64);
        protocol::TapadCalibration cal;
        if (e.contains("ini")) {
          if (!e["ini"].is_string()) throw FormatError::inFile(path, "\"ini\": a file name", e.dump());
          cal = protocol::readTapadIni(resolve(e["ini"].get<std::string>()));
        }
        if (e.contains("factors")) {
          const auto& f = e["factors"];
          if (!f.is_array() || f.size() != 6) throw FormatError::inFile(path, "\"factors\": six positive numbers", e.dump());
          for (int t = 0; t < 6; ++t) {
            if (!f[t].is_number() || !(f[t].get<double>() > 0))
              throw FormatError::inFile(path, "\"factors\": six positive numbers", e.dump());
            cal.factors[t] = f[t].get<double>();
          }
        }
        if (e.contains("polarity")) {
          // Same notation as the ini: six of + and -.
          const std::string text = "transmitter polarity = " + (e["polarity"].is_string() ? e["polarity"].get<std::string>() : "?");
          cal.polarity = protocol::parseTapadIni("[tapad]\n" + text + "\n", path).polarity;
        }
        cfg.cf[c - 1] = effectiveFactors(cal);
      }
    } else {
      throw FormatError::inFile(path, "one of \"polarity\", \"calibration\", \"calibration_dir\", \"solver\"", "\"" + key + "\"");
    }
  }
  return cfg;
}

protocol::PosRecord toRecord(const core::SolveSummary& r) {
  protocol::PosRecord rec;
  const float nan = std::nanf("");
  if (core::hasPose(r.status)) {
    const auto a = core::anglesFromAxis_deg(r.pose.axis);
    rec.x_mm = static_cast<float>(r.pose.p_mm.x());
    rec.y_mm = static_cast<float>(r.pose.p_mm.y());
    rec.z_mm = static_cast<float>(r.pose.p_mm.z());
    rec.phi_deg = static_cast<float>(a.phi_deg);
    rec.theta_deg = static_cast<float>(a.theta_deg);
  } else {
    rec.x_mm = rec.y_mm = rec.z_mm = rec.phi_deg = rec.theta_deg = nan;
  }
  rec.rms = std::isfinite(r.rms) ? static_cast<float>(r.rms) : nan;
  rec.extra = statusCode(r.status);
  return rec;
}

struct Counts {
  std::uint64_t status[5] = {};
};

void runSolve(const std::string& in_path, const std::string& out_path, const std::string& config_path, int threads,
              double rate_hz) {
  SolveConfig cfg = readConfig(config_path);
  protocol::AmpReadOptions read_options;
  read_options.allow_non_finite = true;  // the solver reports them as missing input
  protocol::AmpStreamReader reader(in_path, protocol::SweepFormat::Auto, read_options);
  const protocol::SweepHeader& in_header = reader.header();
  if (in_header.transmitters != core::kTransmitters || in_header.channels != core::kAg500Channels)
    throw DataError(in_path + ": the solver needs AG500 amplitudes (12 channels x 6 transmitters); the file has " +
                    std::to_string(in_header.channels) + " x " + std::to_string(in_header.transmitters));
  if (rate_hz > 0) {
    cfg.options.sample_rate_hz = rate_hz;
  } else if (!cfg.rate_given) {
    cfg.options.sample_rate_hz = in_header.rate_hz > 0 ? in_header.rate_hz : 200;
  }
  if (const std::string why = cfg.options.validate(); !why.empty())
    throw FormatError::inFile(config_path.empty() ? "solver options" : config_path, "valid solver options", why);

  core::FrameSolver solver(cfg.options, cfg.polarity, cfg.cf);
  protocol::SweepHeader out_header;
  out_header.format = protocol::SweepFormat::Ag500Pos;
  out_header.channels = core::kAg500Channels;
  out_header.transmitters = 0;
  out_header.rate_hz = cfg.options.sample_rate_hz;
  protocol::PosStreamWriter writer(out_path, out_header);

  const int channels = core::kAg500Channels;
  const int n_threads = std::max(1, std::min(threads, channels));
  constexpr std::size_t kBlock = 2048;
  std::vector<float> amp(kBlock * channels * 6);
  std::vector<protocol::PosRecord> pos(kBlock * channels);
  std::vector<Counts> counts(n_threads);
  ProgressBar bar("solve", in_header.samples.value_or(0));
  std::uint64_t done = 0;
  for (;;) {
    const std::size_t frames = reader.read(amp.data(), kBlock);
    if (frames == 0) break;
    auto work = [&](int t) {
      for (int c = t; c < channels; c += n_threads) {
        for (std::size_t s = 0; s < frames; ++s) {
          const float* a = &amp[(s * channels + c) * 6];
          core::Vec6 v;
          for (int k = 0; k < 6; ++k) v[k] = a[k];
          const core::SolveSummary r = solver.solveChannel(c, v);
          ++counts[t].status[static_cast<int>(r.status)];
          pos[s * channels + c] = toRecord(r);
        }
      }
    };
    if (n_threads == 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      for (int t = 0; t < n_threads; ++t) pool.emplace_back(work, t);
      for (auto& th : pool) th.join();
    }
    for (std::size_t s = 0; s < frames; ++s) writer.write(&pos[s * channels]);
    done += frames;
    bar.update(done);
  }
  writer.close();
  bar.finish();
  Counts total;
  for (const Counts& c : counts)
    for (int k = 0; k < 5; ++k) total.status[k] += c.status[k];
  std::cerr << "emalive solve: " << done << " samples x " << channels << " channels -> " << out_path
            << "; converged " << total.status[0] << ", recovered " << total.status[1] << ", uncertain "
            << total.status[2] << ", failed " << total.status[3] << ", missing input " << total.status[4] << "\n";
}

}  // namespace

void addSolveCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("solve", "solve sensor positions and orientations from AG500 amplitudes");
  sub->footer(
      "Writes AG500 .pos: x y z (mm) phi theta (deg) rms extra per channel; extra is the status:\n"
      "1 converged, 2 recovered, 3 uncertain, 0 failed, -1 missing input (failed and missing\n"
      "samples have NaN poses). --config JSON: \"polarity\", \"calibration\", \"calibration_dir\",\n"
      "\"solver\" options (docs/solver.md). Output is identical for any --threads.");
  struct Args {
    std::string in, out, config, head_out, layout, head_frame;
    int threads = 1;
    double rate_hz = 0;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("IN", args->in, "AG500 .amp input")->required();
  sub->add_option("OUT", args->out, "AG500 .pos output (overwritten)")->required();
  sub->add_option("--config", args->config, "JSON configuration: calibration, T6 polarity, solver options");
  sub->add_option("--threads", args->threads, "worker threads (channels are split across them)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--rate", args->rate_hz, "sampling rate in Hz (AG500 .amp stores none; default 200)")
      ->check(CLI::Range(protocol::kMinSampleRateHz, protocol::kMaxSampleRateHz));
  sub->add_option("--head-corrected", args->head_out, "also write head-corrected positions to this .pos");
  sub->add_option("--layout", args->layout,
                  "sensor layout NAME|FILE.json naming the reference coils (default: layout.json beside IN, else mngu0)");
  sub->add_option("--head-frame", args->head_frame,
                  "HEADFRAME.json from 'emalive biteplate' (default: the reference-coil rule on the first sample)");
  sub->callback([args] {
    if (args->head_out.empty() && (!args->layout.empty() || !args->head_frame.empty()))
      throw UsageError("--layout and --head-frame only apply with --head-corrected OUT2.pos");
    runSolve(args->in, args->out, args->config, args->threads, args->rate_hz);
    if (!args->head_out.empty()) {
      HeadCorrectOptions head;
      head.layout = args->layout;
      head.sweep = args->in;
      head.head_frame = args->head_frame;
      writeHeadCorrected(args->out, args->head_out, head);
    }
  });

  // `emalive convert IN.amp OUT.{pos,txt,est,bvh}`: solve into a temporary AG500 .pos beside OUT,
  // then convert that to the target format.
  setAmpToPosConverter([](const std::string& in, const std::string& out, const ConvertOptions& options,
                          const TargetFormat& target) -> std::uint64_t {
    const std::string tmp = out + ".solving.pos";
    struct RemoveTmp {
      std::string path;
      ~RemoveTmp() {
        std::error_code ec;
        std::filesystem::remove(path, ec);
      }
    } remove_tmp{tmp};
    runSolve(in, tmp, "", 1, options.rate_hz);
    ConvertOptions from_pos = options;
    from_pos.from = protocol::SweepFormat::Ag500Pos;
    from_pos.to = target.name;
    return convertFile(tmp, out, from_pos);
  });
}

}  // namespace emalive::cli
