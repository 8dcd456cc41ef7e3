#include "server/core/sim/session_simulator.hpp"

#include <cmath>
#include <stdexcept>

#include "server/core/solve/head_frame.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::core {

namespace {

// Independent sub-seeds: 0 motion, 1 head drift, 2 noise.
std::uint64_t subSeed(std::uint64_t seed, int k) {
  std::uint64_t s = seed;
  std::uint64_t out = 0;
  for (int i = 0; i <= k; ++i) out = splitmix64(s);
  return out;
}

int firstOf(const SensorLayout& l, std::initializer_list<SensorRole> roles) {
  for (SensorRole r : roles)
    if (int c = l.findRole(r); c >= 0) return c;
  return -1;
}
}  // namespace

SessionSimulator::SessionSimulator(const SensorLayout& layout, const SimOptions& options)
    : layout_(layout),
      out_layout_(layout),
      options_(options),
      speech_(subSeed(options.seed, 0)),
      synth_(options.noise_digits, subSeed(options.seed, 2), options.polarity) {
  if (!(options_.rate_hz > 0)) throw std::invalid_argument("simulator: rate must be positive");
  if (!(options_.noise_digits >= 0)) throw std::invalid_argument("simulator: noise must be >= 0 digits");
  std::string why;
  auto T = headPoseFromReferences(layout_, restPoses(layout_), -1, &why);
  if (!T) throw std::invalid_argument("simulator: layout '" + layout_.name + "': " + why);
  T_rest_ = *T;
  std::vector<CoilPose> rest_head;
  const Eigen::Isometry3d inv = T_rest_.inverse();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& s : layout_.channels) {
    rest_head.push_back({inv * s.rest_pos_mm, inv.linear() * s.rest_axis});
    centroid += rest_head.back().pos_mm;
  }
  centroid /= std::max(1, layout_.channelCount());
  tract_ = std::make_unique<VocalTract>(layout_, rest_head);
  // Head rotation pivot near the atlanto-occipital joint: behind and below the coil centroid.
  drift_ = std::make_unique<HeadDrift>(subSeed(options.seed, 1), centroid + Eigen::Vector3d(-50, 0, -80),
                                       options_.head_drift_scale);

  if (options_.kind == SweepKind::BitePlate) {
    plate_[0] = firstOf(layout_, {SensorRole::TongueTip});
    plate_[1] = firstOf(layout_, {SensorRole::TongueBlade, SensorRole::TongueDorsum});
    plate_[2] = firstOf(layout_, {SensorRole::TongueDorsum, SensorRole::TongueBack});
    if (plate_[1] == plate_[2]) plate_[2] = firstOf(layout_, {SensorRole::TongueBack});
    if (plate_[0] < 0 || plate_[1] < 0 || plate_[2] < 0 || plate_[1] == plate_[2])
      throw std::invalid_argument("simulator: a bite-plate sweep needs three tongue channels (tip, blade/dorsum, dorsum/back)");
    const SensorRole roles[3] = {SensorRole::BitePlateFront, SensorRole::BitePlateLeft, SensorRole::BitePlateRight};
    for (int k = 0; k < 3; ++k) out_layout_.channels[plate_[k]].role = roles[k];
  }
  if (options_.kind == SweepKind::PalateTrace) {
    trace_channel_ = options_.trace_channel >= 0 ? options_.trace_channel : layout_.findRole(SensorRole::TongueTip);
    if (trace_channel_ < 0 || trace_channel_ >= layout_.channelCount())
      throw std::invalid_argument("simulator: a palate sweep needs a trace channel (no tongue tip in the layout)");
  }
  head_.resize(layout_.channels.size());
  sample_.poses.resize(layout_.channels.size());
  sample_.amp.resize(6 * layout_.channels.size());
}

void SessionSimulator::headPoses(double t, std::vector<CoilPose>& out) {
  const double dt = 1.0 / options_.rate_hz;
  switch (options_.kind) {
    case SweepKind::Speech:
      tract_->speechPoses(speech_.step(dt), out);
      return;
    case SweepKind::BitePlate: {
      ArticulatorState closed;
      closed.jaw_open_deg = 1.5;  // teeth apart by the plate's thickness
      tract_->speechPoses(closed, out);
      const Eigen::Isometry3d& P = tract_->bitePlate().T_head_plate;
      const Eigen::Matrix3d& R = P.linear();
      out[plate_[0]] = {P * BitePlateShape::front(), R.col(0)};
      out[plate_[1]] = {P * BitePlateShape::backLeft(), R.col(1)};
      out[plate_[2]] = {P * BitePlateShape::backRight(), -R.col(1)};
      return;
    }
    case SweepKind::PalateTrace: {
      ArticulatorState open;
      open.jaw_open_deg = 8.0;
      open.tongue_high_mm = -6.0;
      tract_->speechPoses(open, out);
      const PalateShape& pal = tract_->palate();
      const double span = PalateShape::kEnd_mm - PalateShape::kStart_mm;
      const double u = PalateShape::kStart_mm + span * 0.5 * (1.0 - std::cos(kTwoPi * t / 6.0));
      const double y = 1.2 * std::sin(kTwoPi * t / 2.3);
      const double gap = std::max(0.0, 2.5 * std::sin(kTwoPi * t / 1.3 + 1.0) - 2.0);
      const double h = 1e-3;
      const double slope = (PalateShape::heightAt(u + h) - PalateShape::heightAt(u - h)) / (2 * h);
      out[trace_channel_] = {pal.pointAt(u) + Eigen::Vector3d(0, y, -gap),
                             Eigen::Vector3d(1, 0, -slope).normalized()};
      return;
    }
  }
}

const SimSample& SessionSimulator::next() {
  const std::uint64_t index = next_index_++;
  sample_.index = index;
  sample_.t_s = static_cast<double>(index) / options_.rate_hz;
  headPoses(sample_.t_s, head_);
  sample_.T_autokal_head = T_rest_ * drift_->at(sample_.t_s);
  const Eigen::Isometry3d& T = sample_.T_autokal_head;
  for (int c = 0; c < layout_.channelCount(); ++c) {
    if (layout_.channels[c].role == SensorRole::Unused)
      sample_.poses[c] = {layout_.channels[c].rest_pos_mm, layout_.channels[c].rest_axis};
    else
      sample_.poses[c] = {T * head_[c].pos_mm, (T.linear() * head_[c].axis).normalized()};
  }
  synth_.amplitudesForPoses(sample_.poses, sample_.amp.data());
  return sample_;
}

}  // namespace emalive::core
