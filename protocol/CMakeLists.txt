# emalive_protocol: file formats, device link framing, stream messages. std + nlohmann-json; no threads.
add_library(emalive_protocol STATIC)
target_include_directories(emalive_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_protocol PUBLIC nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
target_sources(emalive_protocol PRIVATE format_error.cpp frame.cpp pose_angles.cpp read_file.cpp)
# Each folder lists its own sources.
include(formats/sources.cmake)
include(link/sources.cmake)
include(mesh/sources.cmake)
include(anim/sources.cmake)
include(messages/sources.cmake)
target_sources(emalive_protocol PRIVATE calibration/tapad_ini.cpp)
# Real-time protocols of the articulographs' own servers (Carstens cs5recorder, NDI RTC3D).
include(device/cs5.cmake OPTIONAL)
include(device/rtc3d.cmake OPTIONAL)
