#include "server/core/sim/vocal_tract.hpp"
#include "protocol/math_constants.hpp"

#include <algorithm>
#include <cmath>

namespace emalive::core {

namespace {
constexpr double kRadPerDeg = kPi / 180.0;

Eigen::Matrix3d rotY_deg(double a) { return Eigen::AngleAxisd(a * kRadPerDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rotX_deg(double a) { return Eigen::AngleAxisd(a * kRadPerDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rotZ_deg(double a) { return Eigen::AngleAxisd(a * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
}  // namespace

double PalateShape::heightAt(double u_mm) {
  const double u = std::clamp(u_mm, 0.0, 70.0);
  return -6.0 + 20.0 * std::pow(std::sin(kPi * u / 70.0), 0.6);
}

Eigen::Vector3d PalateShape::pointAt(double u_mm) const {
  return anchor_mm + Eigen::Vector3d(-u_mm, 0, heightAt(u_mm));
}

double PalateShape::zAtX(double x_mm) const {
  const double u = std::clamp(anchor_mm.x() - x_mm, kStart_mm, kEnd_mm);
  return anchor_mm.z() + heightAt(u);
}

VocalTract::VocalTract(const SensorLayout& layout, std::vector<CoilPose> rest_head)
    : layout_(layout), rest_(std::move(rest_head)) {
  auto restOf = [&](SensorRole r) -> const CoilPose* {
    const int c = layout_.findRole(r);
    return c >= 0 ? &rest_[c] : nullptr;
  };
  // Anchor the mandible on the jaw coil, else estimate it from the lower lip or the tongue tip.
  Eigen::Vector3d jaw = Eigen::Vector3d(60, 0, -30);
  if (auto p = restOf(SensorRole::Jaw)) jaw = p->pos_mm;
  else if (auto p2 = restOf(SensorRole::LowerLip)) jaw = p2->pos_mm + Eigen::Vector3d(-10, 0, -6);
  else if (auto p3 = restOf(SensorRole::TongueTip)) jaw = p3->pos_mm + Eigen::Vector3d(10, 0, -14);
  jaw_pivot_ = jaw + Eigen::Vector3d(-85, 0, 45);

  // Palate and bite plate hang off the upper incisors (else estimated from the tongue tip).
  Eigen::Vector3d incisor = jaw + Eigen::Vector3d(1, 0, 30);
  if (auto p = restOf(SensorRole::RefUpperIncisor)) incisor = p->pos_mm;
  else if (auto p2 = restOf(SensorRole::TongueTip)) incisor = p2->pos_mm + Eigen::Vector3d(11, 0, 15);
  palate_.anchor_mm = incisor;
  // The occlusal plane: 12 mm below the incisor gum coil, rising 8 deg towards the back, with a
  // slight yaw and roll so that the frame differs from the reference rule's on every axis.
  plate_.T_head_plate.linear() = rotZ_deg(1.5) * rotY_deg(8.0) * rotX_deg(1.0);
  plate_.T_head_plate.translation() = incisor + Eigen::Vector3d(-4, 0, -12);
}

Eigen::Isometry3d VocalTract::jawTransform(double open_deg) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R = rotY_deg(open_deg);
  T.linear() = R;
  T.translation() = jaw_pivot_ - R * jaw_pivot_ + Eigen::Vector3d(0.25 * open_deg, 0, 0);
  return T;
}

void VocalTract::speechPoses(const ArticulatorState& s, std::vector<CoilPose>& out) const {
  out = rest_;
  const Eigen::Isometry3d jaw = jawTransform(s.jaw_open_deg);
  for (int c = 0; c < layout_.channelCount(); ++c) {
    const CoilPose& r = rest_[c];
    CoilPose& o = out[c];
    double body = 0, tip = 0, pitch_deg = 0, twist = 0;
    switch (layout_.channels[c].role) {
      case SensorRole::TongueTip:
        body = 0.5, tip = 1.0, pitch_deg = 2.5 * s.tip_up_mm - 0.5 * s.tongue_high_mm, twist = 1.0;
        break;
      case SensorRole::TongueBlade:
        body = 0.8, tip = 0.4, pitch_deg = 1.0 * s.tip_up_mm + 0.6 * s.tongue_high_mm, twist = 0.7;
        break;
      case SensorRole::TongueDorsum:
        body = 1.0, pitch_deg = 1.2 * s.tongue_high_mm - 0.8 * s.tongue_front_mm, twist = 0.4;
        break;
      case SensorRole::TongueBack:
        body = 1.0, pitch_deg = 1.5 * s.tongue_high_mm, twist = 0.3;
        break;
      case SensorRole::Jaw:
        o = {jaw * r.pos_mm, jaw.linear() * r.axis};
        continue;
      case SensorRole::LowerLip: {
        const Eigen::Vector3d p = r.pos_mm + Eigen::Vector3d(s.lip_round_mm, 0, s.lower_lip_up_mm);
        o = {jaw * p, jaw.linear() * rotZ_deg(2.0 * s.lip_round_mm) * r.axis};
        continue;
      }
      case SensorRole::UpperLip:
        o = {r.pos_mm + Eigen::Vector3d(s.lip_round_mm, 0, -s.upper_lip_down_mm),
             rotZ_deg(-2.0 * s.lip_round_mm) * r.axis};
        continue;
      default:
        continue;  // references, other and unused coils: rest pose in the head frame
    }
    // Tongue coils: displacement on the mandible, pitch about the lateral axis (positive raises
    // a forward-pointing axis), twist about the midline.
    // The twist also shifts the coil sideways (0.15 mm per degree, i.e. up to ~1 mm).
    const Eigen::Vector3d p = r.pos_mm + Eigen::Vector3d(body * s.tongue_front_mm + tip * s.tip_front_mm,
                                                         0.15 * twist * s.tongue_twist_deg,
                                                         body * s.tongue_high_mm + tip * s.tip_up_mm);
    const Eigen::Vector3d a = rotX_deg(twist * s.tongue_twist_deg) * rotY_deg(-pitch_deg) * r.axis;
    o = {jaw * p, jaw.linear() * a};
  }
}

}  // namespace emalive::core
