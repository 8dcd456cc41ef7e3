#pragma once
// Stage "rig": the built-in demo rig (core/rig/assets: tongue, maxilla, mandible of the mngu0
// layout) or a rig file's, posed from the head-frame coil positions each frame, giving the
// `mesh` stream.
//
// The rig names its coils (hooks, jaw, pins, bind pose). Each name is found in the session's
// layout (docs/rig-file.md): a channel of that name; else a channel whose role is that name
// ("tongue_tip"); else, for the names of the default mngu0 layout the shipped rigs use (T1, T2,
// T3, jaw, ...), the channel with that sensor's role. So the default rig runs on any layout
// whose roles include its coils (an AG501's TT/TB/TD, a Wave's), and a layout without them is a
// clear error at start. The rig keeps the bind pose of its description; capture_bind_pose re-binds it
// to the mean of the next N frames' coil positions. Processing thread only, except
// requestBindPose() (any thread).
//
// A rig with collision starts without it: the signed distance fields of the palate and jaw
// meshes are built on a thread of their own (~1 s for the demo meshes; much more for large
// registered scans or under a sanitizer), so `serve` streams at once, and evaluate() installs
// the collision pass at the first frame after the build is done. The stage's destructor cancels
// a build still running and joins it.
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "protocol/messages/mesh_encoder.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

class RigStage : public Stage {
 public:
  // layout: the session's sensors (names and roles); palate_contour_mm: the session's measured
  // palate (head frame, from `emalive palate`), empty if none. Throws std::runtime_error when a
  // coil the rig needs is not in the layout. rig_file: "" or "demo" = the built-in demo rig,
  // else a rig file (docs/rig-file.md; throws protocol::FormatError naming it).
  explicit RigStage(const core::SensorLayout& layout, const std::vector<Eigen::Vector3d>& palate_contour_mm = {},
                    const std::string& rig_file = "demo");
  ~RigStage() override;
  RigStage(const RigStage&) = delete;
  RigStage& operator=(const RigStage&) = delete;

  // True once the rig's collision pass runs (false while it is built, or when it has none).
  bool collisionActive() const { return rig_.collider() != nullptr; }
  // Blocks until a collision build in progress has finished (tests; any thread but the
  // processing thread's evaluate()). The next evaluate() installs it.
  void waitForCollisionBuild();

  const char* name() const override { return "rig"; }
  // Sets frame.mesh from the poses (head frame).
  void process(PipelineFrame& frame) override;
  // Poses the rig; returns the mesh frame. Coils without a pose hold their last position.
  protocol::MeshFrame evaluate(const std::vector<PipelinePose>& coils);
  // The layout channel of each of the rig's coils, in the rig's order (rig().sensorNames()).
  const std::vector<int>& coilChannels() const { return slot_channel_; }
  void requestBindPose(int samples) { bind_request_.store(samples); }

  // GET /api/mesh body (rest pose, head frame, mm). Immutable after construction.
  const std::string& topologyJson() const { return topology_; }
  // The rest tongue's triangles (the mesh stream's topology). Immutable after construction.
  const Eigen::Matrix3Xi& tongueTriangles() const { return rig_.tongueRest().triangles; }
  protocol::RigInfo info() const;

 private:
  struct RigParts;
  struct ColliderBuild;  // shared with the build thread
  static RigParts loadParts(const std::string& rig_file);
  void startColliderBuild(RigParts& parts);
  void installColliderIfBuilt();
  RigStage(const core::SensorLayout& layout, const std::vector<Eigen::Vector3d>& palate_contour_mm, RigParts&& parts);
  std::string name_;
  core::rig::Rig rig_;
  core::rig::RigFrame frame_;
  std::vector<int> slot_channel_;  // rig slot -> channel
  Eigen::Matrix3Xd coils_mm_;
  std::string topology_;
  std::size_t jaw_vertices_ = 0;
  std::atomic<int> bind_request_{0};
  int bind_remaining_ = 0, bind_count_ = 0;
  Eigen::Matrix3Xd bind_sum_;
  std::shared_ptr<ColliderBuild> collider_build_;  // null when none is pending
  std::thread collider_thread_;
};

}  // namespace emalive::server
