# Tests of cli/ (emalive_add_test calls).
# `emalive convert` / `emalive info`: run the built binary on real and generated files.
emalive_add_test(cli_convert_info_test SOURCES convert_info_cli_test.cpp LIBS emalive_protocol nlohmann_json::nlohmann_json)
add_dependencies(cli_convert_info_test emalive)
# `emalive simulate` / `biteplate` / `palate`: the built binary end to end on simulated sessions.
emalive_add_test(cli_simulate_test SOURCES simulate_test.cpp LIBS emalive_protocol emalive_core nlohmann_json::nlohmann_json)
add_dependencies(cli_simulate_test emalive)
# `emalive solve`: the built binary on generated .amp files and the real demo trial.
emalive_add_test(cli_solve_test SOURCES solve_cli_test.cpp LIBS emalive_core)
add_dependencies(cli_solve_test emalive)
# `emalive animate`: simulated sessions to .glb and PLY/OBJ sequences; the .glb checked by its
# bytes, by three.js's GLTFLoader (node) and by Blender's glTF importer when they are installed.
emalive_add_test(cli_animate_test SOURCES animate_cli_test.cpp LIBS emalive_rig_io nlohmann_json::nlohmann_json LABELS numeric)
add_dependencies(cli_animate_test emalive)
# The writers behind `emalive animate` (protocol/anim/): GLB container, mesh sequence folder.
emalive_add_test(cli_animate_writers_test SOURCES animate_writers_test.cpp LIBS emalive_protocol nlohmann_json::nlohmann_json)
# `emalive animate`'s .glb through the Khronos glTF validator (web-client/node_modules/gltf-validator):
# no errors, no warnings. Skipped (77) without node or the package.
add_test(NAME cli.animate_gltf_validator
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/animate_gltf_validate.sh $<TARGET_FILE:emalive>
                 ${PROJECT_SOURCE_DIR}/web-client ${CMAKE_CURRENT_SOURCE_DIR}/animate_gltf_validate.mjs)
set_tests_properties(cli.animate_gltf_validator PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS numeric)
