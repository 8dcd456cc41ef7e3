#pragma once
// Decimation of big scans (dental casts have ~10^6 vertices; the rig wants ~10^4) with
// meshoptimizer's quadric-error edge collapse (meshopt_simplify). Target emalive_decimate: core
// stays free of the meshoptimizer link dependency.
//
// Steps: weld vertices with identical positions (scans often repeat a vertex per triangle; the
// seed paper de-duplicated in MeshLab first), then simplify towards the target vertex count.
// meshopt_simplify collapses only edges that keep the topology (no holes are opened, borders stay
// borders), so a watertight scan stays watertight; it counts indices, not vertices, so the index
// target is corrected from the vertices actually kept and the simplification re-run from the
// welded mesh a few times. Unused vertices are dropped; normals are recomputed (area-weighted).
#include "server/core/rig/tri_mesh.hpp"

namespace emalive::core::registration {

struct DecimateOptions {
  int target_vertices = 20000;
  double tolerance = 0.05;      // accept |kept - target| <= tolerance * target
  double max_error_mm = 2.0;    // collapse no further than this geometric error (may stop short)
};

struct DecimateResult {
  rig::TriMesh mesh;
  int input_vertices = 0, welded_vertices = 0;
  double error_mm = 0;          // meshoptimizer's error estimate, in mm
  int passes = 0;
  bool decimated = false;       // false: already at or below the target (only welded)
};

DecimateResult decimateMesh(const rig::TriMesh& mesh, const DecimateOptions& options = {});

}  // namespace emalive::core::registration
