// `emalive simulate OUTDIR --seconds S --seed K [--noise DIGITS] [--layout NAME|FILE.json]
//  [--kind speech|biteplate|palate]`: a synthetic 12-channel AG500 session with ground truth.
// `emalive simulate --from-pos FILE OUTDIR [--map SRC:DST,...] [--offset X,Y,Z]`: AG500
// amplitudes for recorded positions (e.g. the real AG501 sweeps). docs/simulator.md.
//
// Writes OUTDIR/0001.amp (AG500 amp), OUTDIR/0001.truth.pos (AG500 pos, rms 0, extra 0; NaN
// where a channel has no pose), OUTDIR/layout.json and OUTDIR/session.json (how it was made).
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/pos_stream.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/sim/amplitude_synth.hpp"
#include "server/core/sim/session_simulator.hpp"

namespace emalive::cli {

namespace {

using core::CoilPose;
constexpr int kChannels = 12;

struct SimulateArgs {
  std::string outdir, layout, kind = "speech", from_pos, map, offset, polarity = "new";
  double seconds = 10, noise = 1, drift = 1;
  std::uint64_t seed = 1;
  int trace_channel = 0;
};

protocol::PosRecord recordOf(const CoilPose& p) {
  if (!p.valid()) {
    const float n = std::numeric_limits<float>::quiet_NaN();
    return {n, n, n, n, n, n, n};
  }
  const core::SphericalAngles_deg a = core::anglesFromAxis_deg(p.axis);
  return {float(p.pos_mm.x()), float(p.pos_mm.y()), float(p.pos_mm.z()), float(a.phi_deg), float(a.theta_deg), 0.f, 0.f};
}

struct Outputs {
  std::unique_ptr<protocol::AmpStreamWriter> amp;
  std::unique_ptr<protocol::PosStreamWriter> truth;
  std::string dir;
  explicit Outputs(const std::string& outdir, double rate_hz) : dir(outdir) {
    std::error_code ec;
    std::filesystem::create_directories(outdir, ec);
    if (!std::filesystem::is_directory(outdir)) throw DataError("cannot create output folder " + outdir);
    protocol::SweepHeader ha;
    ha.format = protocol::SweepFormat::Ag500Amp;
    ha.channels = kChannels;
    ha.transmitters = 6;
    ha.rate_hz = rate_hz;
    amp = std::make_unique<protocol::AmpStreamWriter>(path("0001.amp"), ha);
    protocol::SweepHeader hp = ha;
    hp.format = protocol::SweepFormat::Ag500Pos;
    hp.transmitters = 0;
    truth = std::make_unique<protocol::PosStreamWriter>(path("0001.truth.pos"), hp);
  }
  std::string path(const char* name) const { return (std::filesystem::path(dir) / name).string(); }
  void write(const std::vector<CoilPose>& poses, const float* amps) {
    protocol::PosRecord rec[kChannels];
    for (int c = 0; c < kChannels; ++c) rec[c] = recordOf(poses[c]);
    amp->write(amps);
    truth->write(rec);
  }
  void close() {
    amp->close();
    truth->close();
  }
};

core::T6Polarity polarityOf(const std::string& s) {
  if (s == "new") return core::T6Polarity::New;
  if (s == "old") return core::T6Polarity::Old;
  throw UsageError("--polarity must be new or old, not '" + s + "'");
}

void runSession(const SimulateArgs& a) {
  core::SimOptions o;
  o.seed = a.seed;
  o.noise_digits = a.noise;
  o.head_drift_scale = a.drift;
  o.polarity = polarityOf(a.polarity);
  if (a.kind == "speech") o.kind = core::SweepKind::Speech;
  else if (a.kind == "biteplate") o.kind = core::SweepKind::BitePlate;
  else if (a.kind == "palate") o.kind = core::SweepKind::PalateTrace;
  else throw UsageError("--kind must be speech, biteplate or palate, not '" + a.kind + "'");
  const core::SensorLayout layout = loadLayout(a.layout.empty() ? "mngu0" : a.layout);
  if (layout.channelCount() != kChannels)
    throw UsageError("layout '" + layout.name + "' has " + std::to_string(layout.channelCount()) +
                     " channels; the AG500 simulator needs 12");
  o.trace_channel = channelOption(a.trace_channel, kChannels, "--trace-channel");
  std::unique_ptr<core::SessionSimulator> sim;
  try {
    sim = std::make_unique<core::SessionSimulator>(layout, o);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  Outputs out(a.outdir, o.rate_hz);
  const std::uint64_t n = static_cast<std::uint64_t>(std::llround(a.seconds * o.rate_hz));
  float amps[kChannels * 6];
  for (std::uint64_t i = 0; i < n; ++i) {
    const core::SimSample& s = sim->next();
    for (int k = 0; k < kChannels * 6; ++k) amps[k] = static_cast<float>(s.amp[k]);
    out.write(s.poses, amps);
  }
  out.close();
  writeTextFile(out.path("layout.json"), core::layoutToJson(sim->outputLayout()));
  nlohmann::ordered_json j;
  j["format"] = "emalive-simulation";
  j["version"] = 1;
  j["kind"] = a.kind;
  j["seed"] = a.seed;
  j["noise_digits"] = a.noise;
  j["head_drift_scale"] = a.drift;
  j["polarity"] = a.polarity;
  j["rate_hz"] = o.rate_hz;
  j["samples"] = n;
  j["layout"] = layout.name;
  if (o.kind == core::SweepKind::PalateTrace) j["trace_channel"] = sim->traceChannel() + 1;
  writeTextFile(out.path("session.json"), j.dump(2) + "\n");
  std::cerr << "emalive simulate: " << n << " samples (" << a.kind << ", seed " << a.seed << ", noise " << a.noise
            << " digits) in " << a.outdir << "\n";
}

// "1:1,2:2" -> {src0 -> dst0}; default: every non-empty source channel 1..12 onto itself.
std::vector<std::pair<int, int>> parseMap(const std::string& text, int src_channels) {
  std::vector<std::pair<int, int>> m;
  std::vector<bool> used(kChannels, false);
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto colon = item.find(':');
    int s = 0, d = 0;
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      std::size_t e1 = 0, e2 = 0;
      s = std::stoi(item.substr(0, colon), &e1);
      d = std::stoi(item.substr(colon + 1), &e2);
      if (e1 != colon || e2 != item.size() - colon - 1) throw std::invalid_argument("junk");
    } catch (const std::exception&) {
      throw UsageError("--map: expected SRC:DST pairs like 1:1,5:3, found '" + item + "'");
    }
    if (s < 1 || s > src_channels) throw UsageError("--map: source channel " + std::to_string(s) + " outside 1.." + std::to_string(src_channels));
    if (d < 1 || d > kChannels) throw UsageError("--map: AG500 channel " + std::to_string(d) + " outside 1..12");
    if (used[d - 1]) throw UsageError("--map: AG500 channel " + std::to_string(d) + " mapped twice");
    used[d - 1] = true;
    m.emplace_back(s - 1, d - 1);
  }
  if (m.empty()) throw UsageError("--map: no channel pairs");
  return m;
}

bool emptyRecord(const protocol::PosRecord& r) {
  return r.x_mm == 0 && r.y_mm == 0 && r.z_mm == 0 && r.phi_deg == 0 && r.theta_deg == 0;
}

void runFromPos(const SimulateArgs& a) {
  // Pass 1: which channels hold data, and the mean of their positions (the default shift).
  std::vector<std::pair<int, int>> map;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  protocol::SweepHeader header;
  std::vector<CoilPose> first;
  {
    protocol::PosStreamReader r(a.from_pos);
    header = r.header();
    const int nc = header.channels;
    std::vector<protocol::PosRecord> rec(nc);
    std::vector<bool> has(nc, false);
    std::vector<Eigen::Vector3d> sum(nc, Eigen::Vector3d::Zero());
    std::vector<long> cnt(nc, 0);
    first.assign(nc, CoilPose::missing());
    while (r.next(rec.data()))
      for (int c = 0; c < nc; ++c) {
        const CoilPose p = coilPoseFromRecord(rec[c]);
        if (emptyRecord(rec[c]) || !p.valid()) continue;
        has[c] = true;
        sum[c] += p.pos_mm;
        ++cnt[c];
        if (!first[c].valid()) first[c] = p;
      }
    if (a.map.empty()) {
      for (int c = 0; c < std::min(nc, kChannels); ++c)
        if (has[c]) map.emplace_back(c, c);
    } else {
      map = parseMap(a.map, nc);
    }
    long total = 0;
    for (const auto& [s, d] : map) mean += sum[s], total += cnt[s];
    if (total == 0) throw DataError(a.from_pos + ": the mapped channels hold no valid position");
    mean /= static_cast<double>(total);
  }
  Eigen::Vector3d shift = -mean;
  if (!a.offset.empty()) {
    std::stringstream ss(a.offset);
    std::string v;
    int k = 0;
    try {
      while (std::getline(ss, v, ',') && k < 3) shift[k++] = std::stod(v);
    } catch (const std::exception&) {
      k = -1;
    }
    if (k != 3) throw UsageError("--offset: expected X,Y,Z in mm, found '" + a.offset + "'");
  }

  // Layout: the given one, or one derived from the source's channel names.
  core::SensorLayout layout;
  if (!a.layout.empty()) {
    layout = loadLayout(a.layout);
    if (layout.channelCount() != kChannels) throw UsageError("layout '" + layout.name + "' must have 12 channels");
  } else {
    layout.name = "from-pos";
    layout.description = "channels of " + a.from_pos + " mapped onto AG500 channels";
    for (int d = 0; d < kChannels; ++d) layout.channels.push_back({"unused" + std::to_string(d + 1), core::SensorRole::Unused, {0, 0, 0}, {1, 0, 0}});
    for (const auto& [s, d] : map) {
      auto& ch = layout.channels[d];
      ch.name = s < static_cast<int>(header.channel_names.size()) && !header.channel_names[s].empty()
                    ? header.channel_names[s] : "ch" + std::to_string(s + 1);
      ch.role = core::SensorRole::Other;
      if (first[s].valid()) ch.rest_pos_mm = first[s].pos_mm + shift, ch.rest_axis = first[s].axis;
    }
  }

  // Pass 2: shift, synthesise, write.
  protocol::PosStreamReader r(a.from_pos);
  Outputs out(a.outdir, header.rate_hz);
  core::AmplitudeSynth synth(a.noise, a.seed, polarityOf(a.polarity));
  std::vector<protocol::PosRecord> rec(header.channels);
  std::vector<CoilPose> poses(kChannels);
  float amps[kChannels * 6];
  std::uint64_t n = 0;
  while (r.next(rec.data())) {
    std::fill(poses.begin(), poses.end(), CoilPose::missing());
    for (int k = 0; k < kChannels * 6; ++k) amps[k] = 0.f;  // unmapped: a dead channel
    for (const auto& [s, d] : map) {
      CoilPose p = emptyRecord(rec[s]) ? CoilPose::missing() : coilPoseFromRecord(rec[s]);
      if (p.valid()) p.pos_mm += shift;
      poses[d] = p;
      const core::Vec6 v = synth.amplitudesForPose(p);  // NaN where the source has no pose
      for (int t = 0; t < 6; ++t) amps[6 * d + t] = static_cast<float>(v[t]);
    }
    out.write(poses, amps);
    ++n;
  }
  out.close();
  writeTextFile(out.path("layout.json"), core::layoutToJson(layout));
  nlohmann::ordered_json j;
  j["format"] = "emalive-simulation";
  j["version"] = 1;
  j["kind"] = "from-pos";
  j["from_pos"] = a.from_pos;
  j["seed"] = a.seed;
  j["noise_digits"] = a.noise;
  j["polarity"] = a.polarity;
  j["rate_hz"] = header.rate_hz;
  j["samples"] = n;
  j["offset_mm"] = {shift.x(), shift.y(), shift.z()};
  nlohmann::ordered_json jm = nlohmann::ordered_json::array();
  for (const auto& [s, d] : map) jm.push_back({{"source", s + 1}, {"ag500", d + 1}});
  j["map"] = jm;
  j["layout"] = layout.name;
  writeTextFile(out.path("session.json"), j.dump(2) + "\n");
  std::cerr << "emalive simulate: " << n << " samples from " << a.from_pos << " at " << header.rate_hz << " Hz, "
            << map.size() << " channels, shift " << shift.x() << "," << shift.y() << "," << shift.z() << " mm -> "
            << a.outdir << "\n";
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("simulate", "synthesise a 12-channel AG500 session with ground truth");
  sub->footer(
      "Writes OUTDIR/0001.amp, OUTDIR/0001.truth.pos, OUTDIR/layout.json, OUTDIR/session.json.\n"
      "Layouts: mngu0 (default), ag501-greek, or FILE.json (docs/simulator.md).\n"
      "--from-pos FILE: amplitudes for recorded positions (any position format), shifted by\n"
      "minus their mean (or --offset), at the file's rate; unmapped channels read 0 (dead).");
  auto a = std::make_shared<SimulateArgs>();
  sub->add_option("OUTDIR", a->outdir, "output folder (created)")->required();
  sub->add_option("--seconds", a->seconds, "duration in seconds (default 10)")->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", a->seed, "random seed (default 1); same seed, same session");
  sub->add_option("--noise", a->noise, "amplitude noise, standard deviation in ADC digits (1/2500; default 1)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--layout", a->layout, "sensor layout NAME or FILE.json (default mngu0)");
  sub->add_option("--kind", a->kind, "speech (default), biteplate (plate on channels T1-T3) or palate (trace)");
  sub->add_option("--trace-channel", a->trace_channel, "palate sweep: channel drawn along the palate (default: tongue tip)");
  sub->add_option("--head-drift", a->drift, "scale of the slow head drift (default 1; 0 = still)")->check(CLI::NonNegativeNumber);
  sub->add_option("--polarity", a->polarity, "T6 polarity of the simulated AG500: new (default) or old");
  sub->add_option("--from-pos", a->from_pos, "synthesise amplitudes for the positions in this file")->check(CLI::ExistingFile);
  sub->add_option("--map", a->map, "--from-pos: SRC:DST channel pairs, 1-based (default: non-empty channels 1-12 onto themselves)");
  sub->add_option("--offset", a->offset, "--from-pos: X,Y,Z mm added to every position (default: minus their mean)");
  sub->callback([a] {
    if (a->from_pos.empty()) {
      if (!a->map.empty() || !a->offset.empty()) throw UsageError("--map and --offset need --from-pos");
      runSession(*a);
    } else {
      if (a->kind != "speech") throw UsageError("--kind does not apply to --from-pos");
      runFromPos(*a);
    }
  });
}

}  // namespace emalive::cli
