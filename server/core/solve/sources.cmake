target_sources(emalive_core PRIVATE
  solve/channel_tracker.cpp
  solve/cramer_rao.cpp
  solve/frame_solver.cpp
  solve/global_search.cpp
  solve/local_solver.cpp
  solve/solver_options.cpp
)
# The global search's scoring loop takes square roots of non-negative numbers only; without errno
# handling GCC and Clang vectorise it.
set_source_files_properties(solve/global_search.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
