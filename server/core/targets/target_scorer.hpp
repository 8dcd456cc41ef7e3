#pragma once
// Scores a target set frame by frame at the device rate (docs/biofeedback.md). Pure: no I/O, no
// threads; the daemon's targets stage owns one and feeds it each frame's poses.
//
// Per target and frame: the distance (sphere and path: sensor to the centre; contour: mean
// distance of the live tongue section to the target contour), the score (1 at or inside
// radius_mm, falling linearly to 0 at outer_mm) and whether the sensor is inside. A missing
// sample (no pose, no section) has distance NaN, score 0, and counts as outside: it ends an
// entry and never hits.
//
// Events, each with the seq and device time of the frame that caused it:
//   enter / leave    the target's inside state changed;
//   hit              inside without a break for dwell_ms (once per entry);
//   trial_start, trial_end, sequence_end   with a sequence (trial_end: hit or not, time to
//                    hit, the trial's mean and peak score).
// Time is the device time; with a sequence it runs only while the sequence runs (pause stops
// it). Steps between frames above 1 s (a replay seek or loop) count as one frame's worth.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/core/targets/target_set.hpp"

namespace emalive::core {

// Score for a distance: 1 at or below radius, linear to 0 at outer, 0 beyond and for NaN.
double targetScore(double distance_mm, double radius_mm, double outer_mm);

// The centre of a sphere or path target at time t_s of its clock.
Eigen::Vector3d targetCentre(const Target& target, double t_s);

enum class TargetEventKind { Enter, Hit, Leave, TrialStart, TrialEnd, SequenceEnd };
const char* toString(TargetEventKind kind);  // "enter", "hit", ...

struct TargetEvent {
  TargetEventKind kind = TargetEventKind::Enter;
  int target = -1;  // index into the set (-1 for sequence_end)
  std::uint64_t seq = 0;
  double t_device_s = 0;
  int trial = 0;    // 1-based number in the sequence (0 without one)
  // trial_end only:
  bool hit = false;
  double time_to_hit_s = 0;  // NaN without a hit
  double mean_score = 0;
  double peak_score = 0;
  bool stopped = false;      // ended by a stop command, not by a hit or the time limit
};

struct TargetReading {
  double distance_mm = 0;  // NaN: missing sample
  double max_mm = 0;       // contour: the worst point's distance; else = distance_mm
  double score = 0;
  bool inside = false;
  bool active = false;     // shown now (always without a sequence; the current trial's with one)
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // sphere and path (paths move)
};

struct TargetFrameInput {
  std::uint64_t seq = 0;
  double t_device_s = 0;
  // Each target's sensor position this frame (NaN when missing), in set order; contour targets'
  // entries are ignored.
  const std::vector<Eigen::Vector3d>* sensor_mm = nullptr;
  // The live midsagittal tongue section (midsagittal_section.hpp); null or empty without a rig.
  const std::vector<Eigen::Vector4d>* tongue_section = nullptr;
};

enum class SequenceState { None, Ready, Running, Paused, Done };  // None: the set has no sequence
const char* toString(SequenceState state);

class TargetScorer {
 public:
  explicit TargetScorer(TargetSet set);

  const TargetSet& set() const { return set_; }
  SequenceState state() const { return state_; }

  // Control (any time between frames). start: the sequence (or, without one, the path clock)
  // starts over at the next frame; pause/resume: the clock stops and goes on; stop: ends the
  // current trial (trial_end with stopped) and the sequence (back to Ready). Return false when
  // the command does not apply (pause while not running, ...).
  bool start();
  bool pause();
  bool resume();
  bool stop();

  // Scores one frame: readings[i] for target i, events appended.
  void update(const TargetFrameInput& in, std::vector<TargetReading>& readings, std::vector<TargetEvent>& events);

  // The current trial's target (-1 none) and 1-based trial number (0 none).
  int currentTarget() const { return trial_target_; }
  int currentTrial() const { return trial_number_; }
  int trialCount() const { return static_cast<int>(schedule_.size()); }

 private:
  struct PerTarget {
    bool inside = false;
    double inside_since_s = 0;
    bool hit_this_entry = false;
  };
  void beginTrial(std::size_t index, const TargetFrameInput& in, std::vector<TargetEvent>& events);
  void endTrial(const TargetFrameInput& in, bool stopped, std::vector<TargetEvent>& events);
  TargetEvent event(TargetEventKind kind, int target, const TargetFrameInput& in) const;

  TargetSet set_;
  std::vector<int> schedule_;  // target index per trial
  std::vector<PerTarget> per_;
  SequenceState state_;
  double clock_s_ = 0;
  double last_dt_ = 0;
  std::optional<double> last_t_;
  bool restart_ = false;       // start() asked: the clock restarts at the next frame
  bool stop_pending_ = false;  // stop() asked: end the trial at the next frame
  // The running trial (with a sequence).
  std::size_t next_trial_ = 0;
  int trial_target_ = -1, trial_number_ = 0;
  double trial_start_s_ = 0, rest_until_s_ = 0;
  bool resting_ = false;
  double score_sum_ = 0, peak_ = 0, time_to_hit_ = 0;
  long score_frames_ = 0;
  bool trial_hit_ = false;
};

}  // namespace emalive::core
