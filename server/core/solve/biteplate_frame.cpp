#include "server/core/solve/biteplate_frame.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core {

BitePlateChannels bitePlateChannelsFromLayout(const SensorLayout& layout) {
  return {layout.findRole(SensorRole::BitePlateFront), layout.findRole(SensorRole::BitePlateLeft),
          layout.findRole(SensorRole::BitePlateRight)};
}

BitePlateAccumulator::BitePlateAccumulator(const SensorLayout& layout, BitePlateChannels channels,
                                           BitePlateOrigin origin, HeadFitOptions fit)
    : layout_(layout), ch_(channels), origin_(origin), fit_(fit), refs_(layout.referenceChannels()) {
  for (int k = 0; k < 3; ++k) plate_sum_[k] = plate_sq_[k] = plate_first_[k] = Eigen::Vector3d::Zero();
  ref_pos_sum_.assign(refs_.size(), Eigen::Vector3d::Zero());
  ref_axis_sum_.assign(refs_.size(), Eigen::Vector3d::Zero());
}

bool BitePlateAccumulator::add(const std::vector<CoilPose>& poses) {
  const int plate[3] = {ch_.front, ch_.left, ch_.right};
  auto ok = [&](int c) { return c >= 0 && c < static_cast<int>(poses.size()) && poses[c].valid(); };
  bool usable = ok(plate[0]) && ok(plate[1]) && ok(plate[2]);
  if (usable && !tracker_) {
    // The template: this sample's reference coils, all of which must be present.
    HeadFrame t;
    t.definition = "first_sample";
    for (int c : refs_) {
      if (!ok(c)) {
        usable = false;
        break;
      }
      HeadReferenceCoil r;
      r.channel = c;
      r.name = layout_.channels[c].name;
      r.role = layout_.channels[c].role;
      r.pos_mm = poses[c].pos_mm;
      r.axis = poses[c].axis.normalized();
      t.references.push_back(r);
    }
    if (usable && !t.references.empty()) tracker_.emplace(t, fit_);
    else usable = false;
  }
  HeadFit f;
  if (usable) {
    f = tracker_->fit(poses);
    usable = f.ok && f.missing == 0;
  }
  if (!usable) {
    ++quality_.samples_skipped;
    return false;
  }
  for (int k = 0; k < 3; ++k) {
    const CoilPose p = HeadTracker::toHead(f, poses[plate[k]]);
    // Sums about the first sample's value: the spread is then free of cancellation.
    if (quality_.samples_used == 0) plate_first_[k] = p.pos_mm;
    const Eigen::Vector3d d = p.pos_mm - plate_first_[k];
    plate_sum_[k] += d;
    plate_sq_[k] += d.cwiseProduct(d);
  }
  for (std::size_t k = 0; k < refs_.size(); ++k) {
    const CoilPose p = HeadTracker::toHead(f, poses[refs_[k]]);
    ref_pos_sum_[k] += p.pos_mm;
    ref_axis_sum_[k] += p.axis.normalized();
  }
  residual_sum_ += f.residual_mm;
  quality_.max_ref_residual_mm = std::max(quality_.max_ref_residual_mm, f.residual_mm);
  ++quality_.samples_used;
  return true;
}

std::optional<HeadFrame> BitePlateAccumulator::finish(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return std::nullopt;
  };
  const int n = quality_.samples_used;
  if (n == 0) return fail("no usable sample (bite-plate sensors or reference coils missing throughout)");
  Eigen::Vector3d mean[3];
  double var = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d md = plate_sum_[k] / n;
    var += (plate_sq_[k] / n - md.cwiseProduct(md)).cwiseMax(0.0).sum();
    mean[k] = plate_first_[k] + md;
  }
  quality_.plate_spread_mm = std::sqrt(var / 3.0);
  quality_.mean_ref_residual_mm = residual_sum_ / n;
  const Eigen::Vector3d back = 0.5 * (mean[1] + mean[2]);
  Eigen::Vector3d x = mean[0] - back;
  const Eigen::Vector3d lr = mean[1] - mean[2];
  quality_.plate_length_mm = x.norm();
  quality_.plate_width_mm = lr.norm();
  if (!(x.norm() > 1.0) || !(lr.norm() > 1.0))
    return fail("degenerate bite plate: the sensors are less than 1 mm apart");
  x.normalize();
  Eigen::Vector3d z = x.cross(lr);
  if (!(z.norm() > 1e-3 * lr.norm())) return fail("degenerate bite plate: the three sensors are collinear");
  z.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Vector3d origin = mean[0];
  HeadFrame out;
  out.definition = "biteplate";
  out.origin = "biteplate_front";
  if (origin_ == BitePlateOrigin::UpperIncisor) {
    const int inc = layout_.findRole(SensorRole::RefUpperIncisor);
    auto it = std::find(refs_.begin(), refs_.end(), inc);
    if (inc < 0 || it == refs_.end()) return fail("origin upper-incisor: the layout has no ref_upper_incisor coil");
    origin = ref_pos_sum_[it - refs_.begin()] / n;
    out.origin = "ref_upper_incisor";
  }
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  const Eigen::Matrix3d Rt = R.transpose();
  const HeadFrame& tmpl = tracker_->frame();
  for (std::size_t k = 0; k < refs_.size(); ++k) {
    HeadReferenceCoil r = tmpl.references[k];
    r.pos_mm = Rt * (ref_pos_sum_[k] / n - origin);
    r.axis = (Rt * ref_axis_sum_[k]).normalized();
    out.references.push_back(r);
  }
  const char* names[3] = {"biteplate_front", "biteplate_left", "biteplate_right"};
  for (int k = 0; k < 3; ++k) out.landmarks_mm.emplace_back(names[k], Rt * (mean[k] - origin));
  out.direction_weight_mm2 = fit_.direction_weight_mm2 > 0 ? fit_.direction_weight_mm2 : 2500.0;
  return out;
}

}  // namespace emalive::core
