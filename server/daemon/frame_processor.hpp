#pragma once
// The processing step of the daemon as one interface: a device frame in, the sensor poses (and,
// with a rig, the mesh) out. The daemon's processing thread is its only caller, so an
// implementation needs no locking; the real one is the StagePipeline (solve or device poses,
// head correction, rig, live palate), each stage timed.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "protocol/frame.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"
#include "server/hub/latency_stats.hpp"

namespace emalive::server {

class TargetsStage;

// A stage's name and its latency histogram (owned by the processor; read from any thread).
struct StageLatency {
  std::string stage;
  const LatencyStats* stats = nullptr;
};

class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  // out.poses has channels() entries afterwards.
  virtual void process(const protocol::Frame& frame, PipelineFrame& out) = 0;
  // Number of channels it reports.
  virtual int channels() const = 0;
  // The rig's topology (GET /api/mesh) and description; empty / nullopt without a rig.
  // Immutable after construction (read from the network thread).
  virtual const std::string& meshTopology() const {
    static const std::string kNone;
    return kNone;
  }
  virtual std::optional<protocol::RigInfo> rigInfo() const { return std::nullopt; }
  // Whether processed frames may carry palate messages (the `palate` stream of hello).
  virtual bool livePalate() const { return false; }
  // Any thread: re-bind the rig to the next `samples` frames. False without a rig.
  virtual bool requestBindPose(int /*samples*/) { return false; }
  // The biofeedback targets stage (docs/biofeedback.md); null for a processor without one.
  virtual TargetsStage* targets() { return nullptr; }
  // The stages in processing order with their latencies (empty for a processor without stages).
  virtual std::vector<StageLatency> stageLatencies() const { return {}; }
};

}  // namespace emalive::server
