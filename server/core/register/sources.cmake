# Registration of a speaker's own scans (docs/register.md): rigid point-to-plane ICP with robust
# weights, midsagittal (symmetry) plane, palate region, mandible placement. Eigen only, no I/O;
# nanoflann (header-only, Debian libnanoflann-dev) is used privately for the k-d trees.
find_package(nanoflann REQUIRED GLOBAL)
target_sources(emalive_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/surface_index.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robust_loss.cpp
  ${CMAKE_CURRENT_LIST_DIR}/symmetry_plane.cpp
  ${CMAKE_CURRENT_LIST_DIR}/palate_region.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rigid_icp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/palate_registration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mandible_placement.cpp)
target_link_libraries(emalive_core PRIVATE nanoflann::nanoflann)
# Decimation of big scans with meshoptimizer: a small library of its own so that emalive_core
# stays Eigen-only at link time.
find_package(meshoptimizer REQUIRED GLOBAL)
add_library(emalive_decimate STATIC ${CMAKE_CURRENT_LIST_DIR}/decimate.cpp)
target_link_libraries(emalive_decimate PUBLIC emalive_core PRIVATE meshoptimizer::meshoptimizer)
