#pragma once
// Input side of `emalive animate` (docs/animate.md): the coil positions a rig reads, sample by
// sample, in the head frame. Reads any position file or an AG500 .amp (solved on the fly with
// the default solver options, like PoseSweepReader), head-corrects it the way
// `emalive solve --head-corrected` does (reference rule on the first sample whose reference
// coils all have a pose, or a bite-plate HEADFRAME.json), and maps the rig's sensor names onto
// the session's (`--map RIG=SESSION`, `RIG=-` to hold a rig sensor at its bind position).
#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace emalive::cli {

class ProgressBar;

struct SessionOptions {
  std::string layout;             // NAME|FILE.json; empty: layout.json beside IN, else mngu0
  std::string head_frame;         // HEADFRAME.json; empty: the reference rule
  bool head_correct = true;       // false: positions are used as they are (already head frame)
  std::vector<std::string> map;   // "RIG=SESSION" or "RIG=-"
  double sample_rate_hz = 0;      // 0: the file's rate (AG500 .amp has none: 200)
};

struct SessionCoils {
  std::vector<std::string> rig_sensors;  // rig slot names
  std::vector<std::string> sources;      // per slot: the session sensor, or "" when held
  std::vector<int> channels;             // per slot: 0-based session channel, -1 when held
  double rate_hz = 0;
  // 3 × slots per sample, mm, head frame; NaN where the coil (or the head fit) had no pose.
  std::vector<Eigen::Matrix3Xd> samples;
  bool solved = false;                   // the input was amplitudes
  std::string layout_name;
  std::uint64_t head_unfitted = 0;       // samples without a head fit (all coils NaN)
};

// Parses the --map items against the rig's sensors and the session's channel names. Returns,
// per rig slot, the session channel (-1 = held). Throws UsageError on a malformed item or an
// unknown name, DataError naming a rig sensor that the session lacks and no item maps.
std::vector<int> mapSensors(const std::vector<std::string>& rig_sensors, const std::vector<std::string>& channel_names,
                            const std::vector<std::string>& map, const std::string& in_path);

// Samples in the file's header (0 when it does not say).
std::uint64_t headerSampleCount(const std::string& in_path);

// Reads the whole session; `bar` (may be null) is advanced per sample. Throws FormatError on bad
// files, UsageError/DataError as mapSensors, DataError when head correction is impossible.
SessionCoils loadSessionCoils(const std::string& in_path, const std::vector<std::string>& rig_sensors,
                              const SessionOptions& options, ProgressBar* bar = nullptr);

}  // namespace emalive::cli
