# emalive_drivers: the frame-source interface and its sources (serial, USB, replay, synthetic).
# Uses protocol, Asio and libusb; never links emalive_core (the synthetic source takes a generator).
add_library(emalive_drivers STATIC)
target_include_directories(emalive_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_drivers PUBLIC emalive_protocol emalive_log emalive_asio PkgConfig::LIBUSB Threads::Threads)
include(sources.cmake)
