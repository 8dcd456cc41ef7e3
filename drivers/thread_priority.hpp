#pragma once
// Real-time scheduling for the threads a frame passes through (the source's, processing, the
// hub's network thread): SCHED_FIFO at a given priority, so that a frame is not kept waiting
// behind other work for the few milliseconds a loaded 2-core machine's scheduler can take to
// wake a thread (docs/pipeline.md, "Latency"). Needs CAP_SYS_NICE (root, or the systemd unit's
// AmbientCapabilities): without it the thread keeps its normal policy and the reason is returned.
#include <string>

namespace emalive::drivers {

// The calling thread. priority 0 does nothing; 1..99. Returns "" on success, else why not.
std::string setCurrentThreadRealtime(int priority);

}  // namespace emalive::drivers
