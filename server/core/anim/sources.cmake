# Offline animation numerics: a reduced morph-target basis of a deforming mesh. Eigen only.
target_sources(emalive_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/morph_basis.cpp)
