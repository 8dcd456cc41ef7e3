# Fuzz targets. Each target is a file defining LLVMFuzzerTestOneInput.
# - With EMALIVE_FUZZ (clang): a libFuzzer binary, run briefly by ctest (label "fuzz") on its corpus.
# - Otherwise: the same code linked with standalone_main.cpp, which replays every corpus file once
#   (regression tests for past crashes, corpus/<target>/regression_*).
set(EMALIVE_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs under ctest")

# `fuzzers` builds every fuzz target and nothing else (the test command's fuzzing build).
add_custom_target(fuzzers)

function(emalive_add_fuzzer name source)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EMALIVE_FUZZ)
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE ${F_LIBS})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-work/${name})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME fuzz.${name}
      COMMAND ${name} -max_total_time=${EMALIVE_FUZZ_SECONDS} -rss_limit_mb=2048
              -print_final_stats=1 ${work} ${corpus})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
    add_dependencies(fuzzers ${name})
  else()
    add_executable(${name} ${source} standalone_main.cpp)
    target_link_libraries(${name} PRIVATE ${F_LIBS})
    add_test(NAME fuzz_regression.${name} COMMAND ${name} ${corpus})
  endif()
endfunction()

include(formats.cmake OPTIONAL)
include(link.cmake OPTIONAL)
include(rig.cmake OPTIONAL)
include(server.cmake OPTIONAL)
include(sim.cmake OPTIONAL)
include(reliability.cmake OPTIONAL)
include(cs5.cmake OPTIONAL)
include(rtc3d.cmake OPTIONAL)
