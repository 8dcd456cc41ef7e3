# Benchmarks (Google Benchmark). Not run by ctest: they print figures, tests check correctness.
function(emalive_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${B_LIBS})
endfunction()
include(sources.cmake OPTIONAL)
