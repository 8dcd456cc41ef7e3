# Articulatory rig (NURBS + hooks + spline IK + envelopes + skinning + jaw hinge). Eigen only.
target_sources(emalive_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/arc_length_polyline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bind_pose.cpp
  ${CMAKE_CURRENT_LIST_DIR}/coil_pins.cpp
  ${CMAKE_CURRENT_LIST_DIR}/envelope.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hook.cpp
  ${CMAKE_CURRENT_LIST_DIR}/jaw_hinge.cpp
  ${CMAKE_CURRENT_LIST_DIR}/live_palate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nurbs_curve.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig_description.cpp
  ${CMAKE_CURRENT_LIST_DIR}/signed_distance_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/skinning.cpp
  ${CMAKE_CURRENT_LIST_DIR}/spline_ik.cpp
  ${CMAKE_CURRENT_LIST_DIR}/surface_point.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tongue_collider.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tri_mesh.cpp)
# Procedural demo anatomy (pure geometry) for config/assets.
target_sources(emalive_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/assets/demo_assets.cpp
  ${CMAKE_CURRENT_LIST_DIR}/assets/mesh_builder.cpp)
# Rig files (JSON + mesh files): not part of the I/O-free core, a small library of its own.
add_library(emalive_rig_io STATIC ${CMAKE_CURRENT_LIST_DIR}/io/rig_file.cpp)
target_link_libraries(emalive_rig_io PUBLIC emalive_core emalive_protocol)
# The tool that (re)writes config/assets/*.ply and config/rigs/mngu0.json from the demo geometry.
add_executable(emalive_make_assets ${CMAKE_CURRENT_LIST_DIR}/assets/make_assets_main.cpp)
target_link_libraries(emalive_make_assets PRIVATE emalive_rig_io)
target_compile_definitions(emalive_make_assets PRIVATE
  EMALIVE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
# The skinning kernel's normalisation (1/sqrt) vectorises only without errno semantics.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/skinning.cpp PROPERTIES
  COMPILE_OPTIONS -fno-math-errno)
