# emalive_core: AG500 model, simulator, solver, head correction, rig, animation basis. Eigen only; no I/O, no threads.
add_library(emalive_core STATIC)
target_include_directories(emalive_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_core PUBLIC Eigen3::Eigen)
include(model/sources.cmake)
include(sim/sources.cmake)
include(solve/sources.cmake)
include(solve/head_sources.cmake)
include(rig/sources.cmake)
include(register/sources.cmake)
include(anim/sources.cmake)
include(targets/sources.cmake)

# The numerics at -O3 in a release build (the top CMakeLists.txt says why).
foreach(lib emalive_core emalive_rig_io)
  target_compile_options(${lib} PRIVATE $<$<CONFIG:Release>:-O3>)
endforeach()
