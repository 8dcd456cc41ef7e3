#pragma once
// VocalTract: where each coil of a layout is, in the head frame, for a given articulator state,
// plus the geometry of the simulated bite plate and palate.
//
// Anatomy (head frame, x forward, y left, z up): the mandible rotates about a condylar axis
// 85 mm behind and 45 mm above the jaw coil (and translates forward 0.25 mm per degree, as the
// condyle glides); the tongue and the lower lip ride on the mandible; tongue coils move with the
// tongue body (weight per coil) and the tip, and pitch with the local surface slope; the upper
// lip and the reference coils move only with the head.
#include <Eigen/Geometry>
#include <vector>

#include "server/core/sim/coil_pose.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/sim/speech_motion.hpp"

namespace emalive::core {

// The simulated palate midline: for u (mm behind the anchor, kPalateStart_mm..kPalateEnd_mm)
// the point anchor + (-u, 0, heightAt(u)), head frame.
struct PalateShape {
  static constexpr double kStart_mm = 4.0;
  static constexpr double kEnd_mm = 52.0;
  Eigen::Vector3d anchor_mm = Eigen::Vector3d::Zero();
  static double heightAt(double u_mm);  // -6 + 20 sin(pi u / 70)^0.6
  Eigen::Vector3d pointAt(double u_mm) const;
  // z of the palate at head-frame x (clamped to the traced range).
  double zAtX(double x_mm) const;
};

// The simulated bite plate: front sensor at the plate origin, back sensors at (-40, +-20, 0) in
// the plate frame; the plate frame is the occlusal-plane frame of docs/head-frame.md.
struct BitePlateShape {
  Eigen::Isometry3d T_head_plate = Eigen::Isometry3d::Identity();
  static Eigen::Vector3d front() { return {0, 0, 0}; }
  static Eigen::Vector3d backLeft() { return {-40, 20, 0}; }
  static Eigen::Vector3d backRight() { return {-40, -20, 0}; }
};

class VocalTract {
 public:
  // rest_head: the layout's rest poses already expressed in the head frame.
  VocalTract(const SensorLayout& layout, std::vector<CoilPose> rest_head);

  // Head-frame poses of all coils for a speech state (Unused coils keep their rest pose; the
  // caller leaves them out of the head motion).
  void speechPoses(const ArticulatorState& s, std::vector<CoilPose>& out) const;
  Eigen::Isometry3d jawTransform(double open_deg) const;

  const PalateShape& palate() const { return palate_; }
  const BitePlateShape& bitePlate() const { return plate_; }

 private:
  SensorLayout layout_;
  std::vector<CoilPose> rest_;
  Eigen::Vector3d jaw_pivot_;
  PalateShape palate_;
  BitePlateShape plate_;
};

}  // namespace emalive::core
