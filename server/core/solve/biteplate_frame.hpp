#pragma once
// BitePlateAccumulator: the occlusal-plane head frame from a bite-plate recording.
//
// The speaker bites on a plate carrying three sensors (front, back left, back right) while the
// reference coils are on the head. Every sample is aligned onto the first usable sample's
// reference coils (HeadTracker on a template made from that sample), so head movement during
// the recording cancels; the plate sensors and the reference coils are averaged in that common
// frame. The occlusal frame is then (docs/head-frame.md):
//   origin = the front sensor (or the upper-incisor reference coil),
//   x = from the midpoint of the back sensors to the front sensor (anterior, along the midline),
//   z = x cross (left - right), normalised: normal to the plate, up,   y = z cross x (left),
// and the HeadFrame holds the reference coils' mean poses expressed in it.
#include <optional>
#include <string>
#include <vector>

#include "server/core/sim/coil_pose.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/solve/head_frame.hpp"
#include "server/core/solve/head_tracker.hpp"

namespace emalive::core {

enum class BitePlateOrigin { Front, UpperIncisor };

struct BitePlateChannels {
  int front = -1, left = -1, right = -1;  // 0-based
};
// The channels with roles biteplate_front/_left/_right, or -1 where absent.
BitePlateChannels bitePlateChannelsFromLayout(const SensorLayout& layout);

struct BitePlateQuality {
  int samples_used = 0, samples_skipped = 0;
  double plate_spread_mm = 0;      // rms deviation of the plate sensors from their means
  double mean_ref_residual_mm = 0; // mean reference fit residual over the samples used
  double max_ref_residual_mm = 0;
  double plate_width_mm = 0, plate_length_mm = 0;  // |left-right|, front to back midpoint
};

class BitePlateAccumulator {
 public:
  BitePlateAccumulator(const SensorLayout& layout, BitePlateChannels channels,
                       BitePlateOrigin origin = BitePlateOrigin::Front, HeadFitOptions fit = {});
  // One sample of all channels (Autokal). False when it was skipped (a plate sensor or too
  // many reference coils missing, or the reference fit failed).
  bool add(const std::vector<CoilPose>& poses);
  // nullopt (with *why) when no sample was usable or the plate geometry is degenerate.
  std::optional<HeadFrame> finish(std::string* why = nullptr) const;
  const BitePlateQuality& quality() const { return quality_; }

 private:
  SensorLayout layout_;
  BitePlateChannels ch_;
  BitePlateOrigin origin_;
  HeadFitOptions fit_;
  std::optional<HeadTracker> tracker_;  // template = first usable sample
  std::vector<int> refs_;
  Eigen::Vector3d plate_first_[3], plate_sum_[3], plate_sq_[3];
  std::vector<Eigen::Vector3d> ref_pos_sum_, ref_axis_sum_;
  double residual_sum_ = 0;
  mutable BitePlateQuality quality_;
};

}  // namespace emalive::core
