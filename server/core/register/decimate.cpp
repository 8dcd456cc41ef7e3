#include "server/core/register/decimate.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace emalive::core::registration {

namespace {

// Compacts `indices` over `positions` (xyz floats) into a TriMesh with only the used vertices.
rig::TriMesh compact(const std::vector<float>& positions, const std::vector<unsigned>& indices) {
  std::vector<int> remap(positions.size() / 3, -1);
  rig::TriMesh out;
  int used = 0;
  for (unsigned i : indices)
    if (remap[i] < 0) remap[i] = used++;
  out.positions_mm.resize(3, used);
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (remap[v] >= 0)
      out.positions_mm.col(remap[v]) << positions[3 * v], positions[3 * v + 1], positions[3 * v + 2];
  out.triangles.resize(3, static_cast<Eigen::Index>(indices.size() / 3));
  for (std::size_t i = 0; i < indices.size(); ++i)
    out.triangles(static_cast<Eigen::Index>(i % 3), static_cast<Eigen::Index>(i / 3)) = remap[indices[i]];
  out.normals = rig::vertexNormals(out.positions_mm, out.triangles);
  return out;
}

int usedVertices(const std::vector<unsigned>& indices, std::size_t vertex_count, std::vector<char>& seen) {
  seen.assign(vertex_count, 0);
  int n = 0;
  for (unsigned i : indices)
    if (!seen[i]) seen[i] = 1, ++n;
  return n;
}

}  // namespace

DecimateResult decimateMesh(const rig::TriMesh& mesh, const DecimateOptions& o) {
  DecimateResult out;
  out.input_vertices = mesh.vertexCount();
  const std::size_t vcount = static_cast<std::size_t>(mesh.vertexCount());
  std::vector<unsigned> indices(static_cast<std::size_t>(mesh.triangles.size()));
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<unsigned>(mesh.triangles.data()[i]);
  // Weld identical positions.
  std::vector<unsigned> remap(vcount);
  const std::size_t unique = meshopt_generateVertexRemap(remap.data(), indices.data(), indices.size(),
                                                         mesh.positions_mm.data(), vcount, 3 * sizeof(float));
  std::vector<float> positions(unique * 3);
  meshopt_remapVertexBuffer(positions.data(), mesh.positions_mm.data(), vcount, 3 * sizeof(float), remap.data());
  meshopt_remapIndexBuffer(indices.data(), indices.data(), indices.size(), remap.data());
  // Drop triangles that welding made degenerate.
  std::vector<unsigned> welded;
  welded.reserve(indices.size());
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const unsigned a = indices[t], b = indices[t + 1], c = indices[t + 2];
    if (a != b && b != c && a != c) welded.insert(welded.end(), {a, b, c});
  }
  std::vector<char> seen;
  out.welded_vertices = usedVertices(welded, unique, seen);
  if (out.welded_vertices <= o.target_vertices || o.target_vertices <= 0) {
    out.mesh = compact(positions, welded);
    return out;
  }
  out.decimated = true;
  const float scale = meshopt_simplifyScale(positions.data(), unique, 3 * sizeof(float));
  const float rel_error = scale > 0 ? float(o.max_error_mm / scale) : 1.0f;
  // Index target from the current ratio of indices to vertices, corrected after each pass.
  double per_vertex = double(welded.size()) / out.welded_vertices;
  std::vector<unsigned> dst(welded.size()), best;
  int best_count = 0;
  float best_error = 0;
  for (int pass = 0; pass < 8; ++pass) {
    const std::size_t target_indices =
        std::max<std::size_t>(3, static_cast<std::size_t>(per_vertex * o.target_vertices) / 3 * 3);
    float err = 0;
    const std::size_t n = meshopt_simplify(dst.data(), welded.data(), welded.size(), positions.data(), unique,
                                           3 * sizeof(float), target_indices, rel_error, 0, &err);
    std::vector<unsigned> result(dst.begin(), dst.begin() + static_cast<std::ptrdiff_t>(n));
    const int kept = usedVertices(result, unique, seen);
    out.passes = pass + 1;
    if (best.empty() || std::abs(kept - o.target_vertices) < std::abs(best_count - o.target_vertices)) {
      best = result;
      best_count = kept;
      best_error = err;
    }
    if (std::abs(kept - o.target_vertices) <= o.tolerance * o.target_vertices || kept == 0) break;
    // Stopped short (error bound or topology) with fewer indices than asked: going on cannot help.
    if (kept > o.target_vertices && n > target_indices + 3 * 64) break;
    per_vertex *= double(o.target_vertices) / kept;
  }
  out.error_mm = double(best_error) * scale;
  out.mesh = compact(positions, best);
  return out;
}

}  // namespace emalive::core::registration
