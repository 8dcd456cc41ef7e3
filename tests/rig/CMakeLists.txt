# Tests of the articulatory rig (server/core/rig) and of mesh I/O (protocol/mesh).
emalive_add_test(rig_core_test SOURCES
  nurbs_curve_test.cpp hook_test.cpp spline_ik_test.cpp envelope_test.cpp skinning_test.cpp
  jaw_hinge_test.cpp rig_test.cpp demo_assets_test.cpp coil_pins_test.cpp
  LIBS emalive_rig_io)
# Replaces global operator new to prove Rig::evaluate allocation-free: its own binary.
emalive_add_test(rig_alloc_test SOURCES rig_alloc_test.cpp LIBS emalive_core LABELS numeric)
# The test replaces the global operator new/delete with malloc/free; gcc 12 does not see the
# replacement when it inlines gtest's `new TestClass` and warns of a mismatch that is not there.
target_compile_options(rig_alloc_test PRIVATE -Wno-mismatched-new-delete)
emalive_add_test(rig_io_test SOURCES mesh_io_test.cpp rig_file_test.cpp LIBS emalive_rig_io)
# The seed paper's evaluation on the real AG501 sweeps (docs/rig-evaluation.md); skipped without
# ../shared/data.
emalive_add_test(ag501_eval_test SOURCES ag501_eval_test.cpp LIBS emalive_rig_io LABELS numeric)
# Our rig against Blender 3.4's (skipped without Blender).
add_subdirectory(blender)
# Tongue collision (signed distance fields, collider, rig file section) and the live palate.
emalive_add_test(rig_collision_test SOURCES collision_test.cpp live_palate_test.cpp LIBS emalive_rig_io LABELS numeric)
