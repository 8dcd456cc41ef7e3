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
function(emalive_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE emalive_test_support ${T_LIBS})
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
