# The `emalive` command line. Each subcommand lives in its own cmd_<name>.cpp.
add_library(emalive_cli_lib STATIC)
target_include_directories(emalive_cli_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_cli_lib PUBLIC emalive_protocol emalive_core emalive_drivers emalive_pipeline emalive_daemon emalive_hub CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(emalive_cli_lib PUBLIC EMALIVE_VERSION="${PROJECT_VERSION}")
include(sources.cmake)

add_executable(emalive main.cpp)
target_link_libraries(emalive PRIVATE emalive_cli_lib)

# Under a sanitizer the command-line layer (argument parsing, file plumbing; the work is in the
# libraries) builds at -O1: a third of the sanitizer builds' compile time was CLI11 and these
# files, and nothing here is on the live path of `serve`.
if(EMALIVE_SANITIZE)
  target_compile_options(emalive_cli_lib PRIVATE -O1)
endif()

# CLI11 2.1 is header-only and about 5 s of codegen per translation unit at -O2: the subcommands
# build as a few unity batches, so its inline functions are compiled once per batch, not per file.
set_target_properties(emalive_cli_lib PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
