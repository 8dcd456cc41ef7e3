#include "server/daemon/rig_stage.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/log/log.hpp"

namespace emalive::server {
namespace {

nlohmann::json meshJson(const core::rig::TriMesh& m) {
  std::vector<float> v(m.positions_mm.data(), m.positions_mm.data() + m.positions_mm.size());
  std::vector<int> t(m.triangles.data(), m.triangles.data() + m.triangles.size());
  return {{"vertices", v}, {"triangles", t}};
}

// The layout channel for one of the rig's coil names (see rig_stage.hpp), or -1.
int channelForRigCoil(const core::SensorLayout& layout, const std::string& name) {
  for (int c = 0; c < layout.channelCount(); ++c)
    if (layout.channels[c].name == name) return c;
  std::optional<core::SensorRole> role = core::roleFromName(name);
  if (!role) {
    const core::SensorLayout mngu0 = core::mngu0Layout();
    for (const auto& ch : mngu0.channels)
      if (ch.name == name) role = ch.role;
  }
  return role ? layout.findRole(*role) : -1;
}

}  // namespace

// The rig and its meshes: the built-in demo (the default rig, config/rigs/mngu0.json) or a file.
// The rig is made without collision; `collision` holds what the collider build needs.
struct RigStage::RigParts {
  std::string name;
  core::rig::TriMesh maxilla, mandible;
  std::optional<core::rig::Rig> rig;
  std::optional<core::rig::RigDescription> collision;  // the full description, when it collides
};

// The collider build's state, shared by the stage and the build thread.
struct RigStage::ColliderBuild {
  std::atomic<bool> cancel{false};
  std::mutex mutex;
  std::condition_variable done_cv;
  // Guarded by mutex:
  bool done = false;
  std::optional<core::rig::TongueCollider> result;
  std::string error;
  double seconds = 0;
};

RigStage::RigParts RigStage::loadParts(const std::string& rig_file) {
  RigParts p;
  auto deferCollision = [&p](core::rig::RigDescription& d) {
    if (d.collision.enabled) p.collision = d;
    d.collision.enabled = false;
  };
  if (rig_file.empty() || rig_file == "demo") {
    auto a = core::rig::assets::makeDemoAssets();
    p.name = "mngu0-demo";
    core::rig::RigDescription d = core::rig::assets::defaultRigDescription(a);
    deferCollision(d);
    p.rig.emplace(std::move(d), std::move(a.tongue));
    p.maxilla = std::move(a.maxilla);
    p.mandible = std::move(a.mandible);
    return p;
  }
  // The rig file's parser has checked that every mesh collision names exists.
  core::rig::io::LoadedRig loaded = core::rig::io::loadRigFile(rig_file);
  p.name = std::filesystem::path(rig_file).stem().string();
  deferCollision(loaded.file.rig);
  p.rig.emplace(core::rig::io::makeRig(loaded, rig_file));
  p.maxilla = std::move(loaded.maxilla);
  p.mandible = std::move(loaded.mandible);
  return p;
}

void RigStage::startColliderBuild(RigParts& parts) {
  if (!parts.collision) return;
  auto build = std::make_shared<ColliderBuild>();
  collider_build_ = build;
  // The thread works on its own copies: nothing but `build` is shared.
  collider_thread_ = std::thread([build, d = std::move(*parts.collision), tongue = rig_.tongueRest(),
                                  maxilla = parts.maxilla, mandible = parts.mandible] {
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<core::rig::TongueCollider> result;
    std::string error;
    try {
      result = core::rig::Rig::makeCollider(d, tongue, maxilla, mandible, &build->cancel);
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(build->mutex);
    build->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    build->result = std::move(result);
    build->error = std::move(error);
    build->done = true;
    build->done_cv.notify_all();
  });
}

void RigStage::installColliderIfBuilt() {
  if (!collider_build_) return;
  {
    // Never waits in the processing thread: a lock the build thread holds means not done yet.
    std::unique_lock<std::mutex> lock(collider_build_->mutex, std::try_to_lock);
    if (!lock.owns_lock() || !collider_build_->done) return;
    if (collider_build_->result) {
      rig_.setCollider(std::move(*collider_build_->result));
      logging::logf(logging::Level::Info, "serve: rig %s: collision with palate and teeth on (fields built in %.1f s)",
                    name_.c_str(), collider_build_->seconds);
    } else {
      logging::logf(logging::Level::Warn, "serve: rig %s: collision stays off: %s", name_.c_str(),
                    collider_build_->error.c_str());
    }
  }
  collider_thread_.join();
  collider_build_.reset();
}

void RigStage::waitForCollisionBuild() {
  const std::shared_ptr<ColliderBuild> build = collider_build_;
  if (!build) return;
  std::unique_lock<std::mutex> lock(build->mutex);
  build->done_cv.wait(lock, [&] { return build->done; });
}

RigStage::~RigStage() {
  if (collider_thread_.joinable()) {
    collider_build_->cancel.store(true);
    collider_thread_.join();
  }
}

RigStage::RigStage(const core::SensorLayout& layout, const std::vector<Eigen::Vector3d>& palate_contour_mm,
                   const std::string& rig_file)
    : RigStage(layout, palate_contour_mm, loadParts(rig_file)) {}

RigStage::RigStage(const core::SensorLayout& layout, const std::vector<Eigen::Vector3d>& palate_contour_mm,
                   RigParts&& parts)
    : name_(parts.name), rig_(std::move(*parts.rig)) {
  for (const std::string& name : rig_.sensorNames()) {
    const int channel = channelForRigCoil(layout, name);
    if (channel < 0) {
      std::string role_hint;
      if (auto role = core::roleFromName(name)) role_hint = name;
      for (const auto& ch : core::mngu0Layout().channels)
        if (ch.name == name) role_hint = core::roleName(ch.role);
      throw std::runtime_error("the rig " + name_ + " needs the coil '" + name + "'" +
                               (role_hint.empty() ? "" : " (role " + role_hint + ")") + ": layout '" + layout.name +
                               "' has no sensor of that name" + (role_hint.empty() ? "" : " or role"));
    }
    slot_channel_.push_back(channel);
  }
  frame_ = rig_.makeFrame();
  coils_mm_.resize(3, static_cast<Eigen::Index>(slot_channel_.size()));
  bind_sum_ = Eigen::Matrix3Xd::Zero(3, coils_mm_.cols());
  nlohmann::json contour = nlohmann::json::array();
  for (const Eigen::Vector3d& p : palate_contour_mm) contour.push_back({p.x(), p.y(), p.z()});
  jaw_vertices_ = static_cast<std::size_t>(parts.mandible.vertexCount());
  topology_ = nlohmann::json{{"tongue", meshJson(rig_.tongueRest())},
                             {"jaw", meshJson(parts.mandible)},
                             {"palate", meshJson(parts.maxilla)},
                             {"palate_contour", contour}}
                  .dump();
  // Last: once the thread runs nothing may throw here (a joinable std::thread member destroyed
  // by a throwing constructor would terminate the process).
  startColliderBuild(parts);
}

protocol::RigInfo RigStage::info() const {
  return {name_, static_cast<std::size_t>(rig_.tongueRest().vertexCount()), jaw_vertices_};
}

void RigStage::process(PipelineFrame& frame) {
  frame.mesh = std::make_shared<protocol::MeshFrame>(evaluate(frame.poses));
}

protocol::MeshFrame RigStage::evaluate(const std::vector<PipelinePose>& coils) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bool all = true;
  for (std::size_t s = 0; s < slot_channel_.size(); ++s) {
    const std::size_t c = static_cast<std::size_t>(slot_channel_[s]);
    const bool ok = c < coils.size() && coils[c].hasPose();
    all = all && ok;
    for (int k = 0; k < 3; ++k) coils_mm_(k, static_cast<Eigen::Index>(s)) = ok ? coils[c].pos_mm[k] : nan;
  }
  if (const int n = bind_request_.exchange(0); n > 0) {
    bind_remaining_ = n;
    bind_count_ = 0;
    bind_sum_.setZero();
  }
  if (bind_remaining_ > 0 && all) {
    bind_sum_ += coils_mm_;
    ++bind_count_;
    if (--bind_remaining_ == 0) rig_.bind(bind_sum_ / double(bind_count_));
  }
  if (!rig_.isBound() && all) rig_.bind(coils_mm_);
  installColliderIfBuilt();
  rig_.evaluate(coils_mm_, frame_);
  protocol::MeshFrame m;
  const auto& p = frame_.tongue_pos_mm;
  m.tongue_xyz.assign(p.data(), p.data() + p.size());
  const Eigen::Matrix4d T = frame_.T_head_mandible.matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m.jaw_T[static_cast<std::size_t>(4 * r + c)] = static_cast<float>(T(r, c));
  return m;
}

}  // namespace emalive::server
