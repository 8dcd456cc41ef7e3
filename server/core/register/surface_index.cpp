#include "server/core/register/surface_index.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>

namespace emalive::core::registration {

using Eigen::Vector3d;

namespace {

// nanoflann dataset adaptor over the indexed vertices.
struct Cloud {
  std::vector<Vector3d> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::uint32_t>;

}  // namespace

struct SurfaceIndex::Impl {
  Cloud cloud;                               // indexed vertices (compacted)
  std::vector<std::array<int, 3>> tris;      // in compacted vertex indices
  std::vector<int> tri_source;               // original triangle index
  std::vector<Vector3d> normals;             // per indexed triangle
  std::vector<std::vector<int>> incident;    // compacted vertex -> indexed triangles
  std::unique_ptr<Tree> tree;
  int neighbours = 6;
};

SurfaceIndex::SurfaceIndex(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
                           const std::vector<int>& subset, int neighbours)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.neighbours = std::max(1, neighbours);
  std::vector<int> remap(static_cast<std::size_t>(vertices.cols()), -1);
  auto add = [&](int t) {
    const Eigen::Vector3i f = triangles.col(t);
    const Vector3d a = vertices.col(f[0]), b = vertices.col(f[1]), c = vertices.col(f[2]);
    const Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-12)) return;
    std::array<int, 3> local{};
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(f[k])];
      if (r < 0) {
        r = static_cast<int>(m.cloud.points.size());
        m.cloud.points.push_back(vertices.col(f[k]));
        m.incident.emplace_back();
      }
      local[static_cast<std::size_t>(k)] = r;
      m.incident[static_cast<std::size_t>(r)].push_back(static_cast<int>(m.tris.size()));
    }
    m.tris.push_back(local);
    m.tri_source.push_back(t);
    m.normals.push_back(n.normalized());
  };
  if (subset.empty()) {
    for (int t = 0; t < triangles.cols(); ++t) add(t);
  } else {
    for (int t : subset) add(t);
  }
  if (!m.cloud.points.empty()) {
    m.tree = std::make_unique<Tree>(3, m.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    m.tree->buildIndex();
  }
}

SurfaceIndex::~SurfaceIndex() = default;
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

bool SurfaceIndex::empty() const { return impl_->tris.empty(); }
int SurfaceIndex::triangleCount() const { return static_cast<int>(impl_->tris.size()); }

SurfacePoint SurfaceIndex::closest(const Vector3d& p) const {
  const Impl& m = *impl_;
  SurfacePoint best;
  if (m.tris.empty()) return best;
  constexpr int kMax = 32;
  std::array<std::uint32_t, kMax> idx{};
  std::array<double, kMax> d2{};
  const int k = std::min(m.neighbours, kMax);
  const std::size_t found = m.tree->knnSearch(p.data(), static_cast<std::size_t>(k), idx.data(), d2.data());
  double best_d2 = std::numeric_limits<double>::infinity();
  int best_t = -1;
  for (std::size_t i = 0; i < found; ++i) {
    for (int t : m.incident[idx[i]]) {
      const auto& f = m.tris[static_cast<std::size_t>(t)];
      const Vector3d q = closestPointOnTriangle(p, m.cloud.points[static_cast<std::size_t>(f[0])],
                                                m.cloud.points[static_cast<std::size_t>(f[1])],
                                                m.cloud.points[static_cast<std::size_t>(f[2])]);
      const double dd = (q - p).squaredNorm();
      if (dd < best_d2) {
        best_d2 = dd;
        best_t = t;
        best.point = q;
      }
    }
  }
  best.triangle = m.tri_source[static_cast<std::size_t>(best_t)];
  best.normal = m.normals[static_cast<std::size_t>(best_t)];
  best.distance_mm = std::sqrt(best_d2);
  return best;
}

}  // namespace emalive::core::registration
