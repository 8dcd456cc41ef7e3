# emalive_log: the one logger (spdlog to stderr) with levels and rate-limited call sites. Only
# log.cpp includes spdlog.
find_package(spdlog REQUIRED)
add_library(emalive_log STATIC log.cpp)
target_include_directories(emalive_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_log PRIVATE spdlog::spdlog)
