#pragma once
// The processing stage of the daemon as one interface: an amplitude frame in, the sensor poses
// (and, with a rig, the mesh) out. The daemon's processing thread is its only caller, so an
// implementation needs no locking; the real one chains the solver, head correction and rig.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "protocol/formats/pos_record.hpp"
#include "protocol/frame.hpp"
#include "protocol/messages/frame_messages.hpp"
#include "protocol/messages/mesh_encoder.hpp"
#include "protocol/messages/server_messages.hpp"

namespace emalive::server {

struct ProcessedFrame {
  std::vector<protocol::CoilPose> coils;     // per channel, in the configured frame
  std::vector<protocol::PosRecord> records;  // the same as position-file records (BVH lines)
  std::shared_ptr<protocol::MeshFrame> mesh; // null without a rig
  int solver_failures = 0;                   // channels with valid input but no pose
  std::string palate_message;                // a new live palate estimate (about 1 Hz), else empty
};

class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  virtual void process(const protocol::AmpFrame& frame, ProcessedFrame& out) = 0;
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
};

}  // namespace emalive::server
