#pragma once
// SensorLayout: what is glued where in a session. One entry per device channel (index 0 =
// channel 1), each with a name, an anatomical role and a rest pose in the Autokal frame (mm).
// The simulator animates coils by role; head correction finds the reference coils by role.
//
// Frame of the rest poses (docs/simulator.md): Autokal millimetres with the subject facing +x,
// +y towards the subject's left, +z up, the head near the centre of the transmitter sphere. The
// AG500 transmitter positions are mirror-symmetric in y = 0 and transmitters 1 and 4 sit on the
// vertical axis x = y = 0 +- offsets in z, so y = 0 is the natural midsagittal plane.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace emalive::core {

enum class SensorRole {
  TongueTip,
  TongueBlade,
  TongueDorsum,
  TongueBack,
  UpperLip,
  LowerLip,
  Jaw,              // lower incisor / mandible
  RefLeftEar,       // reference behind the left ear (mastoid)
  RefRightEar,
  RefNoseBridge,
  RefUpperIncisor,  // reference on the upper incisors' gum: rigid with the skull
  RefLeft,          // other reference on the left of the head (e.g. AG501 glasses)
  RefRight,
  BitePlateFront,   // bite-plate recording: sensor at the front of the plate
  BitePlateLeft,    // ... at the back left
  BitePlateRight,   // ... at the back right
  Other,            // present but with no anatomical meaning known to emalive
  Unused,           // not attached to the speaker (simulator: fixed in the Autokal frame)
};

// snake_case names used in JSON: "tongue_tip", "ref_left_ear", "biteplate_front", ...
const char* roleName(SensorRole role);
std::optional<SensorRole> roleFromName(const std::string& name);
// All role names, comma-separated (for error messages).
std::string roleNames();
bool isReferenceRole(SensorRole role);

struct SensorSpec {
  std::string name;
  SensorRole role = SensorRole::Unused;
  Eigen::Vector3d rest_pos_mm = Eigen::Vector3d::Zero();  // Autokal
  Eigen::Vector3d rest_axis = Eigen::Vector3d::UnitX();   // Autokal, unit
  // Degrees of freedom the device reports: 5 (position and coil axis, the AG500/AG501 coils and
  // the Wave's 5-DOF sensors) or 6 (also the roll: the Wave's 6-DOF reference). A 6-DOF
  // reference sensor's full rotation can define the head frame directly.
  int dof = 5;
  // For devices that report a full rotation (NDI Wave quaternions): which local axis of the
  // sensor's frame is the coil axis (0 x, 1 y, 2 z). The public RTC3D material does not say;
  // local z is the default (docs/devices.md).
  int coil_axis = 2;
};

struct SensorLayout {
  std::string name;
  std::string description;
  // The frame of the rest poses: "autokal_mm" (the AG500's) or "device_mm" (any other device's
  // own frame, e.g. the NDI Wave field generator's).
  std::string frame = "autokal_mm";
  std::vector<SensorSpec> channels;  // channels[c] is device channel c + 1

  int channelCount() const { return static_cast<int>(channels.size()); }
  // 0-based index of the first channel with this role, or -1.
  int findRole(SensorRole role) const;
  // 0-based indices of all reference channels, in channel order.
  std::vector<int> referenceChannels() const;
};

// The built-in layouts (also in config/layouts/<name>.json; tests check they agree).
// mngu0: 12 AG500 channels, T1-T3, lips, jaw, four reference coils, two unused.
SensorLayout mngu0Layout();
// ag501-greek: the AG501 sweeps of ../shared/data/ag501-greek mapped onto AG500 channels 1-8
// (1 HL, 2 HR glasses references, 3 TB, 4 TD, 5 TT, 6 UL, 7 LL, 8 unlabelled), 9-12 unused.
SensorLayout ag501GreekLayout();
// By name ("mngu0", "ag501-greek"); nullopt when unknown.
std::optional<SensorLayout> builtinLayout(const std::string& name);

}  // namespace emalive::core
