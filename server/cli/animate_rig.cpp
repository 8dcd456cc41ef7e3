#include "server/cli/animate_rig.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

#include "server/cli/cli_support.hpp"
#include "server/daemon/data_folders.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/bind_pose.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/sim/sensor_layout.hpp"

namespace emalive::cli {

namespace rig = core::rig;

struct AnimateRig::Loaded {
  rig::TriMesh tongue, maxilla, mandible;
  std::optional<rig::Rig> rig;
  rig::RigFrame frame;
};

namespace {

// rigs/mngu0.json in the config folder (server/daemon/data_folders.hpp).
std::filesystem::path defaultRigPath() { return server::configFolder() / "rigs" / "mngu0.json"; }

}  // namespace

AnimateRig::AnimateRig(const std::string& rig_path) : loaded_(std::make_unique<Loaded>()) {
  const std::filesystem::path path = rig_path.empty() ? defaultRigPath() : std::filesystem::path(rig_path);
  if (!rig_path.empty() || std::filesystem::exists(path)) {
    const rig::io::LoadedRig file = rig::io::loadRigFile(path);
    loaded_->rig.emplace(rig::io::makeRig(file, path.string()));
    loaded_->tongue = file.tongue;
    loaded_->maxilla = file.maxilla;
    loaded_->mandible = file.mandible;
    name_ = path.string();
  } else {
    const rig::assets::DemoAssets a = rig::assets::makeDemoAssets();
    loaded_->rig.emplace(a.rig, a.tongue, a.maxilla, a.mandible);
    loaded_->tongue = a.tongue;
    loaded_->maxilla = a.maxilla;
    loaded_->mandible = a.mandible;
    name_ = "built-in demo rig (mngu0)";
  }
  loaded_->frame = loaded_->rig->makeFrame();
}

AnimateRig::~AnimateRig() = default;

const std::vector<std::string>& AnimateRig::sensors() const { return loaded_->rig->sensorNames(); }
const rig::TriMesh& AnimateRig::tongueRest() const { return loaded_->rig->tongueRest(); }
const rig::TriMesh& AnimateRig::maxilla() const { return loaded_->maxilla; }
const rig::TriMesh& AnimateRig::mandible() const { return loaded_->mandible; }

void AnimateRig::prepare(SessionCoils coils, const AnimateRigOptions& options) {
  coils_ = std::move(coils);
  rig::Rig& r = *loaded_->rig;
  const std::uint64_t n = coils_.samples.size();
  if (options.bind_from >= n)
    throw UsageError("--bind-from " + std::to_string(options.bind_from) + ": the session has samples 0.." +
                     std::to_string(n - 1));
  if (options.bind_samples < 1) throw UsageError("--bind-samples must be at least 1");

  // Held slots (RIG=-) sit at the rig's own bind position when it has one, else the origin.
  const Eigen::Index slots = static_cast<Eigen::Index>(coils_.rig_sensors.size());
  Eigen::Matrix3Xd held = Eigen::Matrix3Xd::Zero(3, slots);
  for (const auto& [name, p] : r.description().bind_pose_mm) {
    const int s = r.sensorIndex(name);
    if (s >= 0) held.col(s) = p;
  }
  for (auto& m : coils_.samples)
    for (Eigen::Index s = 0; s < slots; ++s)
      if (coils_.channels[static_cast<std::size_t>(s)] < 0) m.col(s) = held.col(s);

  const std::uint64_t end = std::min<std::uint64_t>(n, options.bind_from + static_cast<std::uint64_t>(options.bind_samples));
  const std::vector<Eigen::Matrix3Xd> window(coils_.samples.begin() + static_cast<std::ptrdiff_t>(options.bind_from),
                                             coils_.samples.begin() + static_cast<std::ptrdiff_t>(end));
  const Eigen::Matrix3Xd bind = rig::medianBindPose(window, static_cast<int>(window.size()));
  for (Eigen::Index s = 0; s < slots; ++s)
    if (!bind.col(s).allFinite())
      throw DataError("sensor '" + coils_.sources[static_cast<std::size_t>(s)] + "' (rig sensor '" +
                      coils_.rig_sensors[static_cast<std::size_t>(s)] + "') has no position in samples " +
                      std::to_string(options.bind_from) + ".." + std::to_string(end - 1) +
                      " to bind the rig to; choose others with --bind-from/--bind-samples");
  r.bind(bind);
  r.evaluate(bind, loaded_->frame);
  tongue_at_bind_ = {loaded_->frame.tongue_pos_mm, loaded_->frame.tongue_normals, r.tongueRest().triangles};

  // Hold-last-position, made explicit so that frames are independent of each other.
  Eigen::Matrix3Xd last = bind;
  for (auto& m : coils_.samples)
    for (Eigen::Index s = 0; s < slots; ++s) {
      if (m.col(s).allFinite()) last.col(s) = m.col(s);
      else m.col(s) = last.col(s);
    }

  const int jaw = r.jawSlot();
  if (jaw >= 0 && coils_.channels[static_cast<std::size_t>(jaw)] >= 0 && r.description().jaw.fitted &&
      options.fit_hinge) {
    std::vector<Eigen::Vector3d> path;
    for (const auto& m : coils_.samples) path.push_back(m.col(jaw));
    const rig::JawHingeFit fit = r.fitJaw(path);
    jaw_note_ = fit.ok ? "jaw hinge fitted: radius " + std::to_string(fit.radius_mm) + " mm, rms " +
                             std::to_string(fit.rms_mm) + " mm, arc " + std::to_string(fit.arc_deg) + " deg"
                       : "jaw hinge not fitted (" + fit.message + "), the rig's own hinge is used";
  } else {
    jaw_note_ = jaw >= 0 && coils_.channels[static_cast<std::size_t>(jaw)] < 0 ? "jaw held at rest"
                                                                               : "jaw hinge as given by the rig (not fitted)";
  }

  step_ = 1;
  if (options.rate_hz > 0) step_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(coils_.rate_hz / options.rate_hz)));
  frame_samples_.clear();
  for (std::uint64_t s = 0; s < n; s += step_) frame_samples_.push_back(s);
}

const rig::RigFrame& AnimateRig::evaluate(std::size_t f) {
  loaded_->rig->evaluate(coils_.samples[frame_samples_[f]], loaded_->frame);
  return loaded_->frame;
}

}  // namespace emalive::cli
