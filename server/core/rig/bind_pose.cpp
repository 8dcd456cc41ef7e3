#include "server/core/rig/bind_pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace emalive::core::rig {

Eigen::Matrix3Xd medianBindPose(const std::vector<Eigen::Matrix3Xd>& frames, int count) {
  if (frames.empty()) return {};
  const int used = std::clamp(count, 1, static_cast<int>(frames.size()));
  const Eigen::Index sensors = frames[0].cols();
  Eigen::Matrix3Xd out(3, sensors);
  std::vector<double> values;
  values.reserve(used);
  for (Eigen::Index s = 0; s < sensors; ++s) {
    for (int a = 0; a < 3; ++a) {
      values.clear();
      for (int f = 0; f < used; ++f)
        if (frames[f].cols() > s && std::isfinite(frames[f](a, s))) values.push_back(frames[f](a, s));
      if (values.empty()) {
        out(a, s) = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const std::size_t mid = values.size() / 2;
      std::nth_element(values.begin(), values.begin() + mid, values.end());
      double m = values[mid];
      if (values.size() % 2 == 0) {
        const double lower = *std::max_element(values.begin(), values.begin() + mid);
        m = 0.5 * (m + lower);
      }
      out(a, s) = m;
    }
  }
  return out;
}

}  // namespace emalive::core::rig
