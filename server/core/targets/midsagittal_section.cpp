#include "server/core/targets/midsagittal_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace emalive::core {
namespace {

double pointSegmentDistanceSq(double px, double pz, const Eigen::Vector4d& s) {
  const double dx = s[2] - s[0], dz = s[3] - s[1];
  const double len2 = dx * dx + dz * dz;
  double t = len2 > 0 ? ((px - s[0]) * dx + (pz - s[1]) * dz) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = s[0] + t * dx - px, ez = s[1] + t * dz - pz;
  return ex * ex + ez * ez;
}

}  // namespace

std::vector<Eigen::Vector4d> midsagittalSection(const float* p, int vertices, const Eigen::Matrix3Xi& tri, double y0) {
  std::vector<Eigen::Vector4d> out;
  for (Eigen::Index t = 0; t < tri.cols(); ++t) {
    double xz[4];
    int found = 0;
    for (int e = 0; e < 3 && found < 4; ++e) {
      const int a = tri(e, t), b = tri((e + 1) % 3, t);
      if (a < 0 || b < 0 || a >= vertices || b >= vertices) return out;  // a topology that does not fit: no cut
      const double ya = p[3 * a + 1] - y0, yb = p[3 * b + 1] - y0;
      // One crossing per edge, half-open so a vertex exactly on the plane counts once.
      if ((ya < 0) == (yb < 0)) continue;
      const double s = ya / (ya - yb);
      xz[found++] = p[3 * a] + s * (p[3 * b] - p[3 * a]);
      xz[found++] = p[3 * a + 2] + s * (p[3 * b + 2] - p[3 * a + 2]);
    }
    if (found == 4) out.emplace_back(xz[0], xz[1], xz[2], xz[3]);
  }
  return out;
}

ContourDistance contourDistance(const std::vector<Eigen::Vector4d>& live, const std::vector<Eigen::Vector4d>& target) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (live.empty() || target.empty()) return {nan, nan};
  double sum = 0, max = 0;
  std::size_t n = 0;
  for (const Eigen::Vector4d& s : live)
    for (int end = 0; end < 2; ++end) {
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector4d& q : target) best = std::min(best, pointSegmentDistanceSq(s[2 * end], s[2 * end + 1], q));
      const double d = std::sqrt(best);
      sum += d;
      max = std::max(max, d);
      ++n;
    }
  return {sum / double(n), max};
}

}  // namespace emalive::core
