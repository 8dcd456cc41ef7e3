include(GoogleTest)
find_package(GTest REQUIRED)

# Common test helpers (shared data lookup, temporary folders).
add_library(emalive_test_support INTERFACE)
target_include_directories(emalive_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(emalive_test_support INTERFACE
  EMALIVE_SHARED_DATA_DIR="${EMALIVE_SHARED_DATA_DIR}"
  EMALIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EMALIVE_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(emalive_test_support INTERFACE GTest::gtest GTest::gtest_main GTest::gmock)

# emalive_add_test(NAME SOURCES... LIBS ... [LABELS ...]): one GoogleTest executable, its tests
# discovered. LABELS threaded: the test runs threads (also built and run under TSan, ctest -L threaded).
# LABELS numeric: a long numerical evaluation (solver and rig accuracy on simulated and real
# sessions, collision fields, offline animation, registration) on fixed, trusted inputs. It runs
# in the release build only: under ASan these take minutes each and reach no code the other
# tests, the fuzzers and the serve scripts do not already run there (the scripts drive solver,
# rig and collision every frame). Every test without the label runs under ASan.
function(emalive_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE emalive_test_support ${T_LIBS})
  # The test code itself at -O1 (the libraries it tests keep their optimisation): GoogleTest's
  # macros are costly to optimise and the tests' own loops are not what is measured.
  target_compile_options(${name} PRIVATE -O1)
  set(props TIMEOUT 300)
  if(T_LABELS)
    # Several labels are one property value: keep their ';' through gtest_discover_tests's
    # argument flattening.
    string(REPLACE ";" "\\;" labels "${T_LABELS}")
    list(APPEND props LABELS "${labels}")
    if("threaded" IN_LIST T_LABELS)
      set_property(GLOBAL APPEND PROPERTY EMALIVE_THREADED_TESTS ${name})
    endif()
  endif()
  if(NOT "numeric" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY EMALIVE_SANITIZED_TESTS ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(protocol)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(rig)
add_subdirectory(register)
add_subdirectory(cli)
add_subdirectory(server)
add_subdirectory(faults)
add_subdirectory(security)
add_subdirectory(fuzz)

# Keep this after every add_subdirectory above: it collects what they labelled.
# `threaded_tests` builds only the tests labelled threaded and the `emalive` binary the scripts
# among them drive: the ThreadSanitizer build of the test command (ctest -L threaded).
get_property(emalive_threaded GLOBAL PROPERTY EMALIVE_THREADED_TESTS)
add_custom_target(threaded_tests)
add_dependencies(threaded_tests emalive ${emalive_threaded})
# `sanitized_tests`: every test not labelled numeric, the fuzzers and what the scripts run: the
# AddressSanitizer build of the test command (ctest -LE numeric).
get_property(emalive_sanitized GLOBAL PROPERTY EMALIVE_SANITIZED_TESTS)
add_custom_target(sanitized_tests)
add_dependencies(sanitized_tests emalive make_stream_fixtures ${emalive_sanitized})
if(EMALIVE_FUZZ)
  add_dependencies(sanitized_tests fuzzers)
endif()
