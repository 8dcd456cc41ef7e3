#pragma once
// Biofeedback targets (docs/biofeedback.md): where a sensor must go, how near counts, how long
// it must stay. A target set is what a file (`serve --targets FILE`) or a `targets` control
// message holds; target_set_json.hpp reads and writes it, target_scorer.hpp scores it per frame.
// Coordinates are those the pipeline streams (the head frame by default), millimetres.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace emalive::core {

enum class TargetShape { Sphere, Path, Contour };
const char* toString(TargetShape shape);  // "sphere", "path", "contour"

// A centre that moves between two points: c(t) = from + (to - from) (1 - cos 2 pi f t) / 2,
// t from the sequence start (at `from` then, at `to` after half a period).
struct OscillatingPath {
  Eigen::Vector3d from_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_mm = Eigen::Vector3d::Zero();
  double frequency_hz = 0.5;
};

// A recorded trajectory (a clinician's model production): the centre at time t from the start
// is the trajectory linearly interpolated at t (looped when `loop`, else held at its last point).
// Read from a position file by the daemon; `file` and `file_sensor` say where it came from.
struct TrajectoryPath {
  std::string file;
  std::string file_sensor;
  std::vector<double> t_s;               // from 0, increasing
  std::vector<Eigen::Vector3d> centre_mm;
  bool loop = true;
};

struct Target {
  std::string name;
  // The scored sensor: a sensor name or a role (tongue_tip, ...), resolved against the layout
  // by the daemon; not used by contour targets (they score the rig's tongue section).
  std::string sensor;
  TargetShape shape = TargetShape::Sphere;
  Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();  // sphere
  std::optional<OscillatingPath> oscillate;              // path (one of the two)
  std::optional<TrajectoryPath> trajectory;              // path
  // contour: the midsagittal (x, z) target contour as segments x0 z0 x1 z1 (the viewer's
  // "Set target" cut of the tongue mesh, or a polyline given as points).
  std::vector<Eigen::Vector4d> contour_segments_mm;
  double radius_mm = 3.0;  // inside at or below: score 1
  double outer_mm = 8.0;   // score falls linearly to 0 here
  double dwell_ms = 200.0; // inside this long without a break: a hit
};

// Trials run target after target: each trial shows one target for at most trial_s seconds (it
// ends early on a hit), then rest_s with none; `trials` rounds of `order` (interleaved: t k s
// t k s ...), or each target's trials in a block when !interleave (t t k k s s).
struct TargetSequence {
  std::vector<std::string> order;  // target names
  int trials = 1;
  double trial_s = 5.0;
  double rest_s = 1.0;
  bool interleave = true;
};

struct TargetSet {
  std::vector<Target> targets;
  std::optional<TargetSequence> sequence;  // none: every target active, no trials

  const Target* find(const std::string& name) const {
    for (const Target& t : targets)
      if (t.name == name) return &t;
    return nullptr;
  }
};

}  // namespace emalive::core
