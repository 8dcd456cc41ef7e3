#pragma once
// From the pipeline's poses (double precision, with rotations) to what the streams carry:
// protocol::CoilPose (float32, docs/protocol.md) and position-file records for the BVH lines.
// The only place where poses are rounded to the wire's floats.
#include "protocol/formats/pos_record.hpp"
#include "protocol/messages/frame_messages.hpp"
#include "server/daemon/stages/pipeline_frame.hpp"

namespace emalive::server {

protocol::CoilPose toWire(const PipelinePose& pose);
// A PosRecord from a wire pose (phi/theta from the axis, degrees); NaN without a pose.
protocol::PosRecord toPosRecord(const protocol::CoilPose& pose);

}  // namespace emalive::server
