#pragma once
// HeadFrame: the session's head coordinate system, stored as the reference coils' poses in it.
// Given the reference coils measured in the Autokal frame in any later sample, a rigid fit of
// these template poses onto the measurements gives T_autokal_head for that sample
// (HeadTracker), and every sensor can be expressed in the head frame.
//
// Convention (docs/head-frame.md): right-handed, millimetres, x anterior (forward), y to the
// speaker's left, z up. A HeadFrame comes either from the layout rule below (reference coils
// only) or from a bite-plate recording (BitePlateAccumulator, the occlusal plane).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "server/core/sim/coil_pose.hpp"
#include "server/core/sim/sensor_layout.hpp"

namespace emalive::core {

struct HeadReferenceCoil {
  int channel = 0;  // 0-based device channel
  std::string name;
  SensorRole role = SensorRole::Other;
  Eigen::Vector3d pos_mm = Eigen::Vector3d::Zero();  // in the head frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // in the head frame, unit
  double weight = 1.0;                               // point weight in the rigid fit
};

struct HeadFrame {
  std::string definition;  // "reference_rule" or "biteplate"
  std::string origin;      // what sits at the origin, e.g. "ref_upper_incisor", "biteplate_front"
  std::vector<HeadReferenceCoil> references;
  // Weight of each reference axis in the fit, mm^2 (HeadFitOptions default if 0).
  double direction_weight_mm2 = 2500.0;
  // Named points in the head frame kept for the record (bite-plate sensors, ...).
  std::vector<std::pair<std::string, Eigen::Vector3d>> landmarks_mm;
  std::string source;  // file it was computed from, if any
};

// The reference rule: from the layout's reference coils measured at one instant (poses indexed
// by channel, Autokal), the head frame's pose in the Autokal frame:
//  y = left minus right (ear coils, else the RefLeft/RefRight pair, else Autokal +y);
//  x = from the ear midpoint towards the mean of nose-bridge and upper-incisor coils (else
//      Autokal +x), made orthogonal to y;  z = x cross y;
//  origin = the upper-incisor coil (or origin_channel when >= 0), else the left/right midpoint,
//  else the mean of the reference coils.
// nullopt (with *why) when a needed coil is missing or the axes are degenerate.
std::optional<Eigen::Isometry3d> headPoseFromReferences(const SensorLayout& layout,
                                                        const std::vector<CoilPose>& poses,
                                                        int origin_channel = -1,
                                                        std::string* why = nullptr);

// A HeadFrame by the reference rule: the layout's reference coils at `poses` expressed in the
// head frame that rule defines at that instant. Use the layout's rest poses for a nominal frame,
// or (better) poses measured early in the session.
std::optional<HeadFrame> headFrameFromReferences(const SensorLayout& layout,
                                                 const std::vector<CoilPose>& poses,
                                                 int origin_channel = -1, std::string* why = nullptr);
// Same from the layout's rest poses.
std::optional<HeadFrame> headFrameFromLayout(const SensorLayout& layout, std::string* why = nullptr);

std::vector<CoilPose> restPoses(const SensorLayout& layout);

}  // namespace emalive::core
