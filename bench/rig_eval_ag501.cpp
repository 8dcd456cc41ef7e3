// The seed paper's rig evaluation on the real AG501 tongue sweeps (docs/rig-evaluation.md):
// per sweep and tongue coil, Pearson r per head-frame axis between the coil's trajectory and its
// corresponding vertex's, the coil's range of motion, and the mean coil-vertex offsets.
//
//   rig_eval_ag501 [--rig RIG.json] [--bind-samples N] [--verbose] [--curve-parameter-joints|--blender-joints]
//                  [--pins|--no-pins] [--snap-mm MM] [SWEEP.pos ...]
// Defaults: config/rigs/ag501-greek.json of the source tree, the first 250 samples, and both
// sweeps of ../shared/data/ag501-greek.
#include "server/core/rig/io/rig_file.hpp"
#include "tests/rig/ag501_eval_support.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

using namespace emalive;

int main(int argc, char** argv) {
  std::string rig_path = std::string(EMALIVE_SOURCE_DIR) + "/config/rigs/ag501-greek.json";
  int bind_samples = test::ag501::kBindSamples;
  bool verbose = false, curve_joints = false, blender_joints = false, no_pins = false, pins = false;
  double snap_mm = -1;  // < 0: the rig file's
  std::vector<std::string> sweeps;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rig") && i + 1 < argc) rig_path = argv[++i];
    else if (!std::strcmp(argv[i], "--bind-samples") && i + 1 < argc) bind_samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
    else if (!std::strcmp(argv[i], "--curve-parameter-joints")) curve_joints = true;
    else if (!std::strcmp(argv[i], "--no-pins")) no_pins = true;
    else if (!std::strcmp(argv[i], "--blender-joints")) blender_joints = true;
    else if (!std::strcmp(argv[i], "--pins")) pins = true;
    else if (!std::strcmp(argv[i], "--snap-mm") && i + 1 < argc) snap_mm = std::atof(argv[++i]);
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: %s [--rig RIG.json] [--bind-samples N] [--verbose] [--curve-parameter-joints|--blender-joints] [--pins|--no-pins] [--snap-mm MM] [SWEEP.pos ...]\n", argv[0]);
      return 2;
    } else sweeps.push_back(argv[i]);
  }
  if (sweeps.empty())
    for (const char* name : {"0021.pos", "0022.pos"})
      sweeps.push_back(std::string(EMALIVE_SHARED_DATA_DIR) + "/ag501-greek/" + name);
  try {
    core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(rig_path);
    // Overrides of the rig file: joints at curve parameters or at Blender's arc-length fractions
    // (chain.joints), coil pins on/off (pins), the bind-time snap (pins.snap_mm).
    loaded.file.rig.chain.curve_parameter_joints = loaded.file.rig.chain.curve_parameter_joints || curve_joints;
    if (pins) loaded.file.rig.pins.enabled = true;
    if (no_pins) loaded.file.rig.pins.enabled = false;
    if (blender_joints) loaded.file.rig.chain.curve_parameter_joints = false;
    if (snap_mm >= 0) loaded.file.rig.pins.snap_mm = snap_mm;
    Eigen::Matrix3d rig_bind;
    for (int k = 0; k < 3; ++k) {
      bool found = false;
      for (const auto& [name, p] : loaded.file.rig.bind_pose_mm)
        if (name == test::ag501::kCoils[k]) rig_bind.col(k) = p, found = true;
      if (!found) throw std::runtime_error(rig_path + ": bind_pose lacks " + test::ag501::kCoils[k]);
    }
    std::printf("rig %s: %d tongue vertices, %d bones (joints at %s), %s, bind on the median of the first %d samples\n",
                rig_path.c_str(), loaded.tongue.vertexCount(), loaded.file.rig.chain.bone_count,
                loaded.file.rig.chain.curve_parameter_joints ? "curve parameters" : "arc-length fractions, as Blender",
                loaded.file.rig.pins.enabled
                    ? ("coil pins (radius " + std::to_string(loaded.file.rig.pins.radius_mm) + " mm, snap " +
                       std::to_string(loaded.file.rig.pins.snap_mm) + " mm)").c_str()
                    : "no coil pins",
                bind_samples);
    double sum_r = 0;
    for (const std::string& path : sweeps) {
      core::rig::Rig rig = core::rig::io::makeRig(loaded, rig_path);
      const test::ag501::Sweep sweep = test::ag501::readHeadCorrectedSweep(path);
      const auto t0 = std::chrono::steady_clock::now();
      const test::ag501::SweepFigures f = test::ag501::evaluateSweep(rig, sweep, rig_bind, bind_samples);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("\n%s: %d samples evaluated (%zu read, %.0f Hz, %d without head fit), %.1f us/frame\n",
                  std::filesystem::path(path).filename().c_str(), f.samples, sweep.coils_mm.size(),
                  sweep.rate_hz, sweep.unfitted, 1e6 * s / f.samples);
      std::printf("coil point            bind_gap  r_x    r_y    r_z    offset    tracking mean/max  (coil range x/y/z mm)\n");
      for (const auto& c : f.coils)
        for (const bool att : {false, true}) {
          const test::ag501::Tracking& t = att ? c.attached : c.nearest;
          std::printf("%-4s %-17s %5.2f mm  %.3f  %.3f  %.3f  %5.2f mm  %5.2f / %5.2f mm", c.coil.c_str(),
                      att ? "attached" : ("vertex " + std::to_string(c.vertex)).c_str(), t.bind_gap_mm, t.r[0],
                      t.r[1], t.r[2], t.mean_offset_mm, t.mean_tracking_mm, t.max_tracking_mm);
          if (!att) std::printf("   (%.1f / %.1f / %.1f)", c.range_mm[0], c.range_mm[1], c.range_mm[2]);
          if (verbose) std::printf("   rms err x/y/z %.2f/%.2f/%.2f", t.rms_tracking_mm[0], t.rms_tracking_mm[1], t.rms_tracking_mm[2]);
          if (att && verbose)
            std::printf("   bind in rig frame (%.3f, %.3f, %.3f)", c.bind_rig_mm.x(), c.bind_rig_mm.y(), c.bind_rig_mm.z());
          std::printf("\n");
        }
      if (loaded.file.rig.pins.enabled)
        std::printf("coil pins: largest anchor residual corrected per frame: mean %.2f mm, max %.2f mm\n",
                    f.mean_pin_correction_mm, f.max_pin_correction_mm);
      std::printf("mean r: nearest vertex %.4f (min %.4f), attached point %.4f (min %.4f)\n", f.meanR(false),
                  f.minR(false), f.meanR(true), f.minR(true));
      double off_v = 0, off_a = 0;
      for (const auto& c : f.coils) off_v += c.nearest.mean_offset_mm / 3.0, off_a += c.attached.mean_offset_mm / 3.0;
      std::printf("mean offset: nearest vertex %.2f mm, attached point %.2f mm\n", off_v, off_a);
      sum_r += f.meanR(false);
    }
    std::printf("\nmean r (nearest vertex) over all sweeps %.4f\n", sum_r / sweeps.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rig_eval_ag501: %s\n", e.what());
    return 1;
  }
  return 0;
}
