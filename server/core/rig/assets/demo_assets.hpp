#pragma once
// Procedurally generated demo anatomy for the default (mngu0 layout) rig — our own geometry,
// free to use, change and redistribute (config/assets/LICENSE). Head frame in mm: origin at the
// upper incisor tip, x anterior, y left, z up.
// - tongue: a flattened, tapered tube swept along the rig's bind curve (the curve runs ~5 mm
//   under the dorsum), rounded tip cap, closed root; watertight, one vertex per ring slot. Its
//   sides are narrowed to the room between the teeth: at rest it lies within both dental arches.
// - maxilla: upper dental arch (14 teeth), alveolar ridge and hard palate vault.
// - mandible: lower dental arch (14 teeth) on a U-shaped mandible body with rami to the condyles.
// - the default rig description: NURBS control points, T1/T2/T3 hooks, chain, envelopes, jaw
//   hinge and the bind pose (coil positions on the dorsum at 12, 27 and 45 mm behind the tip,
//   jaw coil on the lower incisors' labial face).
#include "server/core/rig/rig_description.hpp"
#include "server/core/rig/tri_mesh.hpp"

namespace emalive::core::rig::assets {

struct DemoAssets {
  RigDescription rig;
  TriMesh tongue;
  TriMesh maxilla;
  TriMesh mandible;
};

DemoAssets makeDemoAssets();
// The default rig (config/rigs/mngu0.json, the rig of `emalive serve`): the demo rig (the
// paper's, which the Blender cross-check rebuilds) plus what goes beyond the paper: collision
// against the maxilla and the mandible and coil pins on the tongue coils, at their defaults.
RigDescription defaultRigDescription(const DemoAssets& assets);

// The pieces, for tests.
RigDescription demoRigDescription();
// ring_vertices × (body_rings + 13) + 2 vertices; the defaults give ~3 k, (96, 91) ~10 k.
TriMesh demoTongue(const RigDescription& rig, int ring_vertices = 48, int body_rings = 52);
TriMesh demoMaxilla();
TriMesh demoMandible();

}  // namespace emalive::core::rig::assets
