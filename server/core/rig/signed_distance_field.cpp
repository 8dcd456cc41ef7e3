#include "server/core/rig/signed_distance_field.hpp"

#include "server/core/rig/rig_error.hpp"
#include "server/core/geometry/closest_point_on_triangle.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace emalive::core::rig {

namespace {

using V3 = Eigen::Vector3d;

int findRoot(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// The mesh prepared for distance and sign queries (set-up only).
struct Surface {
  std::vector<V3> p;
  std::vector<Eigen::Vector3i> tri;  // non-degenerate triangles
  std::vector<V3> face_n;            // unit face normals
  std::vector<std::array<V3, 3>> edge_n;        // edge pseudo-normals (ab, bc, ca)
  std::vector<std::array<bool, 3>> edge_rim;    // open-sheet rim edges
  std::vector<V3> vert_n;            // angle-weighted vertex pseudo-normals
  std::vector<char> vert_rim;        // vertex on an open-sheet rim
  std::vector<int> comp;             // component per triangle
  std::vector<char> comp_closed;
  std::vector<std::vector<int>> comp_tris;

  // Closest point of triangle t to q.
  V3 closest(int t, const V3& q) const { return closestPointOnTriangle(q, p[tri[t].x()], p[tri[t].y()], p[tri[t].z()]); }

  // +1 outside, -1 inside, by the pseudo-normal of t's feature closest to q (open sheets).
  float sign(int t, const V3& q) const {
    using F = TriangleFeature;
    const Eigen::Vector3i& v = tri[t];
    const TrianglePoint c = closestOnTriangle(q, p[v.x()], p[v.y()], p[v.z()]);
    V3 n = face_n[t];
    bool rim = false;
    switch (c.feature) {
      case F::Face: break;
      case F::EdgeAB: n = edge_n[t][0], rim = edge_rim[t][0]; break;
      case F::EdgeBC: n = edge_n[t][1], rim = edge_rim[t][1]; break;
      case F::EdgeCA: n = edge_n[t][2], rim = edge_rim[t][2]; break;
      case F::VertexA: n = vert_n[v.x()], rim = vert_rim[v.x()]; break;
      case F::VertexB: n = vert_n[v.y()], rim = vert_rim[v.y()]; break;
      case F::VertexC: n = vert_n[v.z()], rim = vert_rim[v.z()]; break;
    }
    if (rim) return 1.0f;
    return (q - c.point).dot(n) < 0 ? -1.0f : 1.0f;
  }
};

Surface prepare(const TriMesh& mesh) {
  Surface s;
  const int nv = mesh.vertexCount();
  s.p.resize(nv);
  for (int v = 0; v < nv; ++v) s.p[v] = mesh.positions_mm.col(v).cast<double>();
  for (int t = 0; t < mesh.triangleCount(); ++t) {
    const Eigen::Vector3i v = mesh.triangles.col(t);
    const V3 n = (s.p[v.y()] - s.p[v.x()]).cross(s.p[v.z()] - s.p[v.x()]);
    if (n.norm() < 1e-12) continue;  // degenerate: no normal, no area
    s.tri.push_back(v);
    s.face_n.push_back(n.normalized());
  }
  const int nt = static_cast<int>(s.tri.size());
  if (nt == 0) throw RigError("signed distance field: the mesh has no non-degenerate triangle");

  // Components: vertices joined by triangles.
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& v : s.tri) {
    parent[findRoot(parent, v.y())] = findRoot(parent, v.x());
    parent[findRoot(parent, v.z())] = findRoot(parent, v.x());
  }
  std::vector<int> comp_of_root(nv, -1);
  int comps = 0;
  s.comp.resize(nt);
  for (int t = 0; t < nt; ++t) {
    const int r = findRoot(parent, s.tri[t].x());
    if (comp_of_root[r] < 0) comp_of_root[r] = comps++;
    s.comp[t] = comp_of_root[r];
  }
  s.comp_closed.assign(comps, 1);

  // Edges: (min, max) key, triangle, slot; sorted so that equal edges are adjacent.
  struct EdgeRef {
    std::uint64_t key;
    int t, slot;
  };
  std::vector<EdgeRef> edges;
  edges.reserve(3 * nt);
  for (int t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t a = s.tri[t][e], b = s.tri[t][(e + 1) % 3];
      edges.push_back({std::min(a, b) << 32 | std::max(a, b), t, e});
    }
  std::sort(edges.begin(), edges.end(),
            [](const EdgeRef& x, const EdgeRef& y) { return x.key < y.key; });
  s.edge_n.resize(nt);
  s.edge_rim.assign(nt, {false, false, false});
  std::vector<char> edge_single(edges.size(), 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    V3 n = V3::Zero();
    while (j < edges.size() && edges[j].key == edges[i].key) n += s.face_n[edges[j++].t];
    if (j - i != 2) s.comp_closed[s.comp[edges[i].t]] = 0;
    for (std::size_t k = i; k < j; ++k) {
      s.edge_n[edges[k].t][edges[k].slot] = n;
      edge_single[k] = j - i == 1;
    }
    i = j;
  }
  s.vert_rim.assign(nv, 0);
  for (std::size_t k = 0; k < edges.size(); ++k)
    if (edge_single[k] && !s.comp_closed[s.comp[edges[k].t]]) {
      const EdgeRef& e = edges[k];
      s.edge_rim[e.t][e.slot] = true;
      s.vert_rim[s.tri[e.t][e.slot]] = 1;
      s.vert_rim[s.tri[e.t][(e.slot + 1) % 3]] = 1;
    }
  s.vert_n.assign(nv, V3::Zero());
  for (int t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const V3& a = s.p[s.tri[t][e]];
      const V3 u = s.p[s.tri[t][(e + 1) % 3]] - a, w = s.p[s.tri[t][(e + 2) % 3]] - a;
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
      s.vert_n[s.tri[t][e]] += angle * s.face_n[t];
    }

  s.comp_tris.resize(comps);
  for (int t = 0; t < nt; ++t) s.comp_tris[s.comp[t]].push_back(t);
  return s;
}

// The sampling grid and the per-node search of the closest triangle (set-up only).
class GridBuild {
 public:
  GridBuild(const Surface& surface, const V3& origin, double h, const int dims[3], const std::atomic<bool>* cancel)
      : s(surface), o0(origin), h(h), nx(dims[0]), ny(dims[1]), nz(dims[2]), nodes(long(nx) * ny * nz), cancel_(cancel),
        dist(nodes), closest(nodes) {}

  long index(int i, int j, int k) const { return (static_cast<long>(k) * ny + j) * nx + i; }
  V3 node(int i, int j, int k) const { return V3(o0.x() + i * h, o0.y() + j * h, o0.z() + k * h); }
  // Cancellation (SdfOptions::cancel) is polled between batches of work of ~a millisecond.
  void stopIfCancelled() const {
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw RigError("signed distance field: build cancelled");
  }

  // Closest triangle (of `tris`) and distance per node into closest/dist: exact within ~2 voxels
  // of each triangle, then closest-triangle propagation by fast sweeping: each node tries the
  // closest triangles of its 3 upwind face neighbours, in the 8 diagonal sweep orders, twice. A
  // node within 2 voxels already has its exact closest triangle (it lies in the grown box of
  // every triangle that near) and is skipped.
  template <typename DistanceTo>
  void closestField(const std::vector<int>& tris, DistanceTo&& distanceTo) {
    std::fill(dist.begin(), dist.end(), std::numeric_limits<double>::infinity());
    std::fill(closest.begin(), closest.end(), -1);
    const int dims[3] = {nx, ny, nz};
    for (std::size_t done = 0; done < tris.size(); ++done) {
      if (done % 256 == 0) stopIfCancelled();
      const int t = tris[done];
      Eigen::AlignedBox3d tb;
      for (int e = 0; e < 3; ++e) tb.extend(s.p[s.tri[t][e]]);
      int lo[3], hi[3];
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(0, static_cast<int>(std::floor((tb.min()[a] - o0[a]) / h)) - 2);
        hi[a] = std::min(dims[a] - 1, static_cast<int>(std::ceil((tb.max()[a] - o0[a]) / h)) + 2);
      }
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i) {
            const long n = index(i, j, k);
            const double d = distanceTo(t, node(i, j, k));
            if (d < dist[n]) dist[n] = d, closest[n] = t;
          }
    }
    for (int pass = 0; pass < 2; ++pass)
      for (int dirs = 0; dirs < 8; ++dirs) {
        const int di = dirs & 1 ? -1 : 1, dj = dirs & 2 ? -1 : 1, dk = dirs & 4 ? -1 : 1;
        for (int k = dk > 0 ? 0 : nz - 1; k >= 0 && k < nz; k += dk, stopIfCancelled())
          for (int j = dj > 0 ? 0 : ny - 1; j >= 0 && j < ny; j += dj)
            for (int i = di > 0 ? 0 : nx - 1; i >= 0 && i < nx; i += di) {
              const long n = index(i, j, k);
              if (dist[n] <= 2.0 * h) continue;
              for (int m = 1; m < 8; m <<= 1) {
                const int a = i - (m & 1 ? di : 0), b = j - (m & 2 ? dj : 0), c = k - (m & 4 ? dk : 0);
                if (a < 0 || a >= nx || b < 0 || b >= ny || c < 0 || c >= nz) continue;
                const int t = closest[index(a, b, c)];
                if (t < 0 || t == closest[n]) continue;
                const double d = distanceTo(t, node(i, j, k));
                if (d < dist[n]) dist[n] = d, closest[n] = t;
              }
            }
      }
  }

  // Step 1a. Inside masks of the closed components: exact by ray parity along the grid's x
  // lines (lines nudged off the nodes by a tiny odd offset so that they miss edges and vertices).
  void markInsideClosed() {
    const double ey = 1.2345e-5 * h, ez = 2.7183e-5 * h;
    std::vector<std::pair<long, double>> hits;  // (line k·ny + j, crossing x)
    for (int c = 0; c < static_cast<int>(s.comp_closed.size()); ++c) {
      if (!s.comp_closed[c]) continue;
      stopIfCancelled();
      hits.clear();
      for (int t : s.comp_tris[c]) {
        const V3 &a = s.p[s.tri[t].x()], &b = s.p[s.tri[t].y()], &e = s.p[s.tri[t].z()];
        const double det = (b.y() - a.y()) * (e.z() - a.z()) - (b.z() - a.z()) * (e.y() - a.y());
        if (std::abs(det) < 1e-18) continue;  // parallel to the lines
        const int j0 = std::max(0, static_cast<int>(std::ceil((std::min({a.y(), b.y(), e.y()}) - o0.y() - ey) / h)));
        const int j1 = std::min(ny - 1, static_cast<int>(std::floor((std::max({a.y(), b.y(), e.y()}) - o0.y() - ey) / h)));
        const int k0 = std::max(0, static_cast<int>(std::ceil((std::min({a.z(), b.z(), e.z()}) - o0.z() - ez) / h)));
        const int k1 = std::min(nz - 1, static_cast<int>(std::floor((std::max({a.z(), b.z(), e.z()}) - o0.z() - ez) / h)));
        for (int k = k0; k <= k1; ++k)
          for (int j = j0; j <= j1; ++j) {
            const double qy = o0.y() + j * h + ey - a.y(), qz = o0.z() + k * h + ez - a.z();
            const double u = (qy * (e.z() - a.z()) - qz * (e.y() - a.y())) / det;
            const double v = ((b.y() - a.y()) * qz - (b.z() - a.z()) * qy) / det;
            if (u < 0 || v < 0 || u + v > 1) continue;
            hits.push_back({static_cast<long>(k) * ny + j, a.x() + u * (b.x() - a.x()) + v * (e.x() - a.x())});
          }
      }
      std::sort(hits.begin(), hits.end());
      for (std::size_t i = 0; i < hits.size();) {
        std::size_t end = i;
        while (end < hits.size() && hits[end].first == hits[i].first) ++end;
        std::size_t next = i;  // first crossing beyond the node
        for (int x = 0; x < nx; ++x) {
          const double nxp = o0.x() + x * h;
          while (next < end && hits[next].second < nxp) ++next;
          if ((next - i) % 2 == 1) markInside(hits[i].first * nx + x, c);
        }
        i = end;
      }
    }
  }

  // Step 1b. Open sheets: the solid behind them. A node is inside when, of the sheet's
  // triangles, the closest one's closest feature has it behind (pseudo-normal; rim features
  // count as outside).
  void markInsideOpenSheets() {
    auto plain = [&](int t, const V3& q) { return (q - s.closest(t, q)).norm(); };
    for (int c = 0; c < static_cast<int>(s.comp_closed.size()); ++c) {
      if (s.comp_closed[c]) continue;
      closestField(s.comp_tris[c], plain);
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const long n = index(i, j, k);
            if (closest[n] < 0 || s.sign(closest[n], node(i, j, k)) > 0) continue;
            markInside(n, c);
          }
    }
  }

  // Is q (on a triangle of component c) inside another component's solid? Nearest node's mask.
  bool insideOther(const V3& q, int c) const {
    const V3 g = (q - o0) / h;
    const int i = static_cast<int>(std::floor(g.x() + 0.5)), j = static_cast<int>(std::floor(g.y() + 0.5)),
              k = static_cast<int>(std::floor(g.z() + 0.5));
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
    const long n = index(i, j, k);
    return inside_count[n] >= 2 || (inside_count[n] == 1 && inside_owner[n] != c);
  }

  // Step 2. The union's surface: the triangles, less the parts inside another closed component
  // (a tooth root in the gum, a sheet's rim tucked into the ridge). A triangle with all three
  // vertices inside another component is dropped; for the rest, a closest point inside another
  // component does not count. Returns how many triangles were dropped.
  int closestOnExposedSurface() {
    std::vector<int> surface;
    const int nt = static_cast<int>(s.tri.size());
    for (int t = 0; t < nt; ++t) {
      bool all = true;
      for (int e = 0; e < 3 && all; ++e) all = insideOther(s.p[s.tri[t][e]], s.comp[t]);
      if (!all) surface.push_back(t);
    }
    if (surface.empty()) throw RigError("signed distance field: every triangle is buried");
    auto exposed = [&](int t, const V3& q) {
      const V3 c = s.closest(t, q);
      return insideOther(c, s.comp[t]) ? std::numeric_limits<double>::infinity() : (q - c).norm();
    };
    closestField(surface, exposed);
    return nt - static_cast<int>(surface.size());
  }

  // Step 3. Signed values: the distance, negative inside any component's solid.
  std::vector<float> signedValues() const {
    std::vector<float> values(static_cast<std::size_t>(nodes));
    for (long n = 0; n < nodes; ++n) {
      const float sign = inside_count[n] > 0 ? -1.0f : 1.0f;
      values[n] = sign * (closest[n] < 0 ? std::numeric_limits<float>::max() : static_cast<float>(dist[n]));
    }
    return values;
  }

 private:
  void markInside(long n, int component) {
    if (inside_count[n] < 255) ++inside_count[n];
    inside_owner[n] = component;
  }

  const Surface& s;
  const V3 o0;
  const double h;
  const int nx, ny, nz;
  const long nodes;
  const std::atomic<bool>* cancel_;
  std::vector<double> dist;
  std::vector<int> closest;
  std::vector<std::uint8_t> inside_count = std::vector<std::uint8_t>(static_cast<std::size_t>(nodes), 0);
  std::vector<int> inside_owner = std::vector<int>(static_cast<std::size_t>(nodes), -1);
};

}  // namespace

SignedDistanceField::SignedDistanceField(const TriMesh& mesh, const SdfOptions& o) {
  if (!(o.voxel_mm > 0) || !std::isfinite(o.voxel_mm))
    throw RigError("signed distance field: voxel_mm must be > 0");
  if (!(o.padding_mm >= 0)) throw RigError("signed distance field: padding_mm must be >= 0");
  const Surface s = prepare(mesh);
  components_ = static_cast<int>(s.comp_closed.size());
  closed_components_ = static_cast<int>(std::count(s.comp_closed.begin(), s.comp_closed.end(), 1));

  // The grid: the mesh's box with padding, clipped, at voxel_mm.
  Eigen::AlignedBox3d box;
  for (const V3& q : s.p) box.extend(q);
  box.min().array() -= o.padding_mm;
  box.max().array() += o.padding_mm;
  if ((o.clip_min_mm.array() <= o.clip_max_mm.array()).all())
    box = box.intersection(Eigen::AlignedBox3d(o.clip_min_mm, o.clip_max_mm));
  if (box.isEmpty()) throw RigError("signed distance field: the clip box misses the mesh");
  const V3 size = box.sizes();
  const double h = o.voxel_mm;
  long nodes = 1;
  int dims[3];
  for (int a = 0; a < 3; ++a) {
    dims[a] = std::max(2, static_cast<int>(std::ceil(size[a] / h)) + 1);
    nodes *= dims[a];
    if (nodes > o.max_nodes)
      throw RigError("signed distance field: grid of more than " + std::to_string(o.max_nodes) +
                     " nodes (voxel_mm " + std::to_string(h) + " too fine for the mesh)");
  }
  nx_ = dims[0], ny_ = dims[1], nz_ = dims[2];
  origin_ = box.min().cast<float>();
  voxel_ = static_cast<float>(h);
  inv_voxel_ = 1.0f / voxel_;
  cell_diagonal_ = std::sqrt(3.0f) * voxel_;  // bound used by fartherThan (see there)

  GridBuild build(s, box.min(), h, dims, o.cancel);
  build.markInsideClosed();
  build.markInsideOpenSheets();
  buried_triangles_ = build.closestOnExposedSurface();
  values_ = build.signedValues();
}

bool SignedDistanceField::sample(const Eigen::Vector3f& p, float& distance_mm,
                                 Eigen::Vector3f& gradient) const {
  if (values_.empty()) return false;
  const Eigen::Vector3f g = (p - origin_) * inv_voxel_;
  // Written so that NaN fails too.
  if (!(g.x() >= 0.0f && g.y() >= 0.0f && g.z() >= 0.0f && g.x() <= float(nx_ - 1) &&
        g.y() <= float(ny_ - 1) && g.z() <= float(nz_ - 1)))
    return false;
  const int i = std::min(static_cast<int>(g.x()), nx_ - 2);
  const int j = std::min(static_cast<int>(g.y()), ny_ - 2);
  const int k = std::min(static_cast<int>(g.z()), nz_ - 2);
  const float fx = g.x() - i, fy = g.y() - j, fz = g.z() - k;
  const long sx = 1, sy = nx_, sz = static_cast<long>(nx_) * ny_;
  const float* c = values_.data() + index(i, j, k);
  const float c000 = c[0], c100 = c[sx], c010 = c[sy], c110 = c[sx + sy];
  const float c001 = c[sz], c101 = c[sx + sz], c011 = c[sy + sz], c111 = c[sx + sy + sz];
  // Along x first, then y, then z; the gradient is the interpolant's exact derivative.
  const float x00 = c000 + fx * (c100 - c000), x10 = c010 + fx * (c110 - c010);
  const float x01 = c001 + fx * (c101 - c001), x11 = c011 + fx * (c111 - c011);
  const float y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
  distance_mm = y0 + fz * (y1 - y0);
  const float dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
  const float dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
  gradient.x() = (dx0 + fz * (dx1 - dx0)) * inv_voxel_;
  gradient.y() = ((x10 - x00) + fz * ((x11 - x01) - (x10 - x00))) * inv_voxel_;
  gradient.z() = (y1 - y0) * inv_voxel_;
  return true;
}

bool SignedDistanceField::fartherThan(const Eigen::Vector3f& p, float threshold_mm) const {
  if (values_.empty()) return true;
  const Eigen::Vector3f g = (p - origin_) * inv_voxel_;
  if (!(g.x() >= 0.0f && g.y() >= 0.0f && g.z() >= 0.0f && g.x() <= float(nx_ - 1) &&
        g.y() <= float(ny_ - 1) && g.z() <= float(nz_ - 1)))
    return true;
  // The interpolant is at least the smallest of its cell's 8 corners; node values are distances
  // (1-Lipschitz), so each corner is within a cell diagonal of the nearest node's value.
  const int i = static_cast<int>(g.x() + 0.5f), j = static_cast<int>(g.y() + 0.5f),
            k = static_cast<int>(g.z() + 0.5f);
  return values_[index(i, j, k)] - cell_diagonal_ > threshold_mm;
}

}  // namespace emalive::core::rig
