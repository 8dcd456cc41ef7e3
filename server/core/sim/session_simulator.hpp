#pragma once
// SessionSimulator: a synthetic AG500 session, sample by sample, with ground truth.
//
// Per sample it yields the true pose of every channel (Autokal frame) and the six amplitudes the
// AG500 model gives for it plus ADC noise. Motion is generated in the head frame of the layout's
// reference rule (headPoseFromReferences on the rest poses) and carried into the Autokal frame by
// a slow rigid head drift that every head-mounted coil shares (references included). Unused
// coils stay fixed in the Autokal frame (e.g. taped to the head rest).
//
// Sweep kinds:
//  Speech     - speech-like movement (SpeechMotion), the default;
//  BitePlate  - the tongue tip, blade and dorsum channels carry the bite-plate sensors (front,
//               back left, back right), held rigidly between the teeth; outputLayout() renames
//               their roles to biteplate_*;
//  PalateTrace- the trace channel (default: tongue tip) is drawn back and forth along the palate
//               midline, pressed against it with brief losses of contact; mouth open.
// Streaming and constant memory; deterministic for (layout, options): motion and noise come
// from separate Prng streams derived from the seed, so the noise level does not change the motion.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "server/core/sim/amplitude_synth.hpp"
#include "server/core/sim/head_drift.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/sim/speech_motion.hpp"
#include "server/core/sim/vocal_tract.hpp"

namespace emalive::core {

enum class SweepKind { Speech, BitePlate, PalateTrace };

struct SimOptions {
  std::uint64_t seed = 1;
  double noise_digits = 1.0;  // Gaussian amplitude noise, standard deviation in ADC digits
  double rate_hz = 200.0;
  SweepKind kind = SweepKind::Speech;
  T6Polarity polarity = T6Polarity::New;
  double head_drift_scale = 1.0;  // 0 keeps the head still
  int trace_channel = -1;         // PalateTrace: 0-based channel; -1 = the tongue tip
};

struct SimSample {
  std::uint64_t index = 0;
  double t_s = 0;
  std::vector<CoilPose> poses;  // per channel, Autokal (truth)
  std::vector<double> amp;      // 6 per channel, channel-major (the .amp order)
  Eigen::Isometry3d T_autokal_head = Eigen::Isometry3d::Identity();  // true head pose
};

class SessionSimulator {
 public:
  // Throws std::invalid_argument when the layout cannot support the sweep kind (no reference
  // coils, no channels for the bite plate or the palate trace).
  SessionSimulator(const SensorLayout& layout, const SimOptions& options);
  SessionSimulator(const SessionSimulator&) = delete;
  SessionSimulator& operator=(const SessionSimulator&) = delete;

  const SimSample& next();

  // The layout as a recording of this kind would describe it (bite-plate roles renamed).
  const SensorLayout& outputLayout() const { return out_layout_; }
  // The head frame of the reference rule at rest (all motion is defined in it).
  const Eigen::Isometry3d& restHeadPose() const { return T_rest_; }
  const VocalTract& vocalTract() const { return *tract_; }
  int traceChannel() const { return trace_channel_; }

 private:
  void headPoses(double t, std::vector<CoilPose>& out);
  SensorLayout layout_, out_layout_;
  SimOptions options_;
  Eigen::Isometry3d T_rest_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<VocalTract> tract_;
  SpeechMotion speech_;
  std::unique_ptr<HeadDrift> drift_;
  AmplitudeSynth synth_;
  int trace_channel_ = -1;
  std::uint64_t next_index_ = 0;
  int plate_[3] = {-1, -1, -1};
  std::vector<CoilPose> head_;
  SimSample sample_;
};

}  // namespace emalive::core
