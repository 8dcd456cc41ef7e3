#include "server/cli/fake_device_poses.hpp"

#include <limits>
#include <memory>
#include <vector>

#include "protocol/pose_angles.hpp"
#include "server/core/solve/frame_solver.hpp"

namespace emalive::cli {

std::function<void(protocol::Frame&)> makeFakeDevicePoseSolver() {
  struct State {
    core::FrameSolver solver{core::SolverOptions{}, core::T6Polarity::New, protocol::kAg500Channels};
    std::vector<core::SolveSummary> out = std::vector<core::SolveSummary>(protocol::kAg500Channels);
  };
  auto state = std::make_shared<State>();
  return [state](protocol::Frame& f) {
    if (!f.isAg500Amplitudes()) return;
    float amp[protocol::kAg500ValuesPerFrame];
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int c = 0; c < protocol::kAg500Channels; ++c)
      for (int t = 0; t < protocol::kAg500Transmitters; ++t) amp[6 * c + t] = f.channelValid(c) ? f.at(c, t) : nan;
    state->solver.solveFrame(amp, state->out.data());
    for (int c = 0; c < protocol::kAg500Channels; ++c) {
      const core::SolveSummary& s = state->out[static_cast<std::size_t>(c)];
      protocol::PosRecord& r = f.poses[static_cast<std::size_t>(c)].record;
      if (!core::hasPose(s.status)) {
        r = {nan, nan, nan, nan, nan, nan, nan};
        continue;
      }
      double phi = 0, theta = 0;
      protocol::anglesFromAxis({s.pose.axis[0], s.pose.axis[1], s.pose.axis[2]}, phi, theta);
      r = {float(s.pose.p_mm[0]), float(s.pose.p_mm[1]), float(s.pose.p_mm[2]), float(phi), float(theta),
           float(s.rms), 0.0f};
    }
  };
}

std::string cs5DeviceLayoutFor(const core::SensorLayout& layout) {
  for (const char* n : {"ag500", "ag501-12", "ag501-16", "ag501-24"})
    if (layout.name == n) return n;
  return "";
}

}  // namespace emalive::cli
