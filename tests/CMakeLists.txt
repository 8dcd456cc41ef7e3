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

# emalive_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable, its tests discovered.
function(emalive_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE emalive_test_support ${T_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(protocol)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(rig)
add_subdirectory(cli)
add_subdirectory(server)
add_subdirectory(fuzz)
