#include "server/core/sim/sensor_layout.hpp"

#include <utility>

#include "server/core/model/orientation.hpp"

namespace emalive::core {

namespace {

struct RoleEntry {
  SensorRole role;
  const char* name;
};

constexpr RoleEntry kRoles[] = {
    {SensorRole::TongueTip, "tongue_tip"},
    {SensorRole::TongueBlade, "tongue_blade"},
    {SensorRole::TongueDorsum, "tongue_dorsum"},
    {SensorRole::TongueBack, "tongue_back"},
    {SensorRole::UpperLip, "upper_lip"},
    {SensorRole::LowerLip, "lower_lip"},
    {SensorRole::Jaw, "jaw"},
    {SensorRole::RefLeftEar, "ref_left_ear"},
    {SensorRole::RefRightEar, "ref_right_ear"},
    {SensorRole::RefNoseBridge, "ref_nose_bridge"},
    {SensorRole::RefUpperIncisor, "ref_upper_incisor"},
    {SensorRole::RefLeft, "ref_left"},
    {SensorRole::RefRight, "ref_right"},
    {SensorRole::BitePlateFront, "biteplate_front"},
    {SensorRole::BitePlateLeft, "biteplate_left"},
    {SensorRole::BitePlateRight, "biteplate_right"},
    {SensorRole::Other, "other"},
    {SensorRole::Unused, "unused"},
};

SensorSpec spec(const char* name, SensorRole role, double x, double y, double z, double phi_deg,
                double theta_deg) {
  return {name, role, Eigen::Vector3d(x, y, z), axisFromAngles_deg(phi_deg, theta_deg)};
}

}  // namespace

const char* roleName(SensorRole role) {
  for (const auto& e : kRoles)
    if (e.role == role) return e.name;
  return "unused";
}

std::optional<SensorRole> roleFromName(const std::string& name) {
  for (const auto& e : kRoles)
    if (name == e.name) return e.role;
  return std::nullopt;
}

std::string roleNames() {
  std::string s;
  for (const auto& e : kRoles) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

bool isReferenceRole(SensorRole role) {
  switch (role) {
    case SensorRole::RefLeftEar:
    case SensorRole::RefRightEar:
    case SensorRole::RefNoseBridge:
    case SensorRole::RefUpperIncisor:
    case SensorRole::RefLeft:
    case SensorRole::RefRight:
      return true;
    default:
      return false;
  }
}

int SensorLayout::findRole(SensorRole role) const {
  for (int c = 0; c < channelCount(); ++c)
    if (channels[c].role == role) return c;
  return -1;
}

std::vector<int> SensorLayout::referenceChannels() const {
  std::vector<int> refs;
  for (int c = 0; c < channelCount(); ++c)
    if (isReferenceRole(channels[c].role)) refs.push_back(c);
  return refs;
}

// Positions follow an adult head with the ear-canal line ~25 mm behind and the occlusal plane
// ~40 mm below the Autokal origin (docs/simulator.md has the table and the reasoning).
SensorLayout mngu0Layout() {
  SensorLayout l;
  l.name = "mngu0";
  l.description =
      "mngu0-style AG500 layout: T1 tongue tip, T2 blade, T3 dorsum, jaw (lower incisor), upper "
      "and lower lip, references behind each ear, on the nose bridge and the upper incisors; "
      "channels 11-12 unused (fixed on the head rest). Autokal mm, subject facing +x, +y left, +z up.";
  l.channels = {
      spec("T1", SensorRole::TongueTip, 47, 0, -47, 0, -20),
      spec("T2", SensorRole::TongueBlade, 33, 0, -42, 0, -10),
      spec("T3", SensorRole::TongueDorsum, 16, 0, -36, 0, 10),
      spec("jaw", SensorRole::Jaw, 57, 0, -62, 0, -30),
      spec("upperlip", SensorRole::UpperLip, 72, 0, -40, 90, 0),
      spec("lowerlip", SensorRole::LowerLip, 70, 0, -54, 90, -10),
      spec("ref_left_ear", SensorRole::RefLeftEar, -35, 68, -5, 90, 60),
      spec("ref_right_ear", SensorRole::RefRightEar, -35, -68, -5, -90, 60),
      spec("ref_nose", SensorRole::RefNoseBridge, 70, 0, 35, 0, 60),
      spec("ref_upper_incisor", SensorRole::RefUpperIncisor, 58, 0, -32, 0, -60),
      spec("unused11", SensorRole::Unused, -60, 40, -80, 45, 0),
      spec("unused12", SensorRole::Unused, -60, -40, -80, -45, 0),
  };
  return l;
}

// Rest poses: the per-channel medians of ../shared/data/ag501-greek/0021.pos after the default
// --from-pos shift (minus the mean of all valid positions of channels 1-8, 18.95 -38.35
// -54.13 mm), rounded to 0.1 mm / 0.1 deg.
SensorLayout ag501GreekLayout() {
  SensorLayout l;
  l.name = "ag501-greek";
  l.description =
      "AG501 Greek sweeps (../shared/data/ag501-greek) on AG500 channels: 1 HL and 2 HR "
      "(reference glasses), 3 TB tongue back, 4 TD tongue dorsum, 5 TT tongue tip, 6 UL, 7 LL, "
      "8 unlabelled; 9-12 unused. Autokal mm after the default --from-pos shift.";
  l.channels = {
      spec("HL", SensorRole::RefLeft, 4.9, 77.2, 58.0, -80.5, 78.2),
      spec("HR", SensorRole::RefRight, -8.5, -82.7, 56.5, 175.2, 74.3),
      spec("TB", SensorRole::TongueBack, -21.6, 1.8, -2.0, 112.7, -49.6),
      spec("TD", SensorRole::TongueDorsum, -14.4, 2.1, -8.7, 44.4, -41.7),
      spec("TT", SensorRole::TongueTip, -2.8, 1.8, -18.0, 21.3, -5.6),
      spec("UL", SensorRole::UpperLip, 19.1, -1.5, -14.8, 64.2, 31.1),
      spec("LL", SensorRole::LowerLip, 17.7, -1.0, -28.1, 120.8, 15.9),
      spec("ch8", SensorRole::Other, 8.5, 2.3, -40.9, 116.2, -16.1),
      spec("unused9", SensorRole::Unused, -60, 40, -80, 45, 0),
      spec("unused10", SensorRole::Unused, -60, -40, -80, -45, 0),
      spec("unused11", SensorRole::Unused, 60, 40, -80, 135, 0),
      spec("unused12", SensorRole::Unused, 60, -40, -80, -135, 0),
  };
  return l;
}

std::optional<SensorLayout> builtinLayout(const std::string& name) {
  if (name == "mngu0") return mngu0Layout();
  if (name == "ag501-greek") return ag501GreekLayout();
  return std::nullopt;
}

}  // namespace emalive::core
