# Cross-check of the rig against Blender (docs/rig-evaluation.md): export_rig_case writes the
# cases and our evaluated vertices, cross_check.py rebuilds them through Blender's Python API,
# blender_cross_check_test runs both and asserts the agreement (skipped without Blender).
add_executable(export_rig_case export_rig_case.cpp)
target_link_libraries(export_rig_case PRIVATE emalive_core nlohmann_json::nlohmann_json)
emalive_add_test(blender_cross_check_test SOURCES blender_cross_check_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS numeric)
target_compile_definitions(blender_cross_check_test PRIVATE
  EMALIVE_EXPORT_RIG_CASE="$<TARGET_FILE:export_rig_case>"
  EMALIVE_CROSS_CHECK_PY="${CMAKE_CURRENT_SOURCE_DIR}/cross_check.py")
add_dependencies(blender_cross_check_test export_rig_case)
