# The `emalive` command line. Each subcommand lives in its own cmd_<name>.cpp.
add_library(emalive_cli_lib STATIC)
target_include_directories(emalive_cli_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_cli_lib PUBLIC emalive_protocol emalive_core emalive_drivers emalive_pipeline emalive_daemon emalive_hub CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(emalive_cli_lib PUBLIC EMALIVE_VERSION="${PROJECT_VERSION}")
include(sources.cmake)

add_executable(emalive main.cpp)
target_link_libraries(emalive PRIVATE emalive_cli_lib)
