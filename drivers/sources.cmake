target_sources(emalive_drivers PRIVATE
  clock.cpp
  open_source.cpp
  paced_source.cpp
  source_base.cpp
  source_uri.cpp
  thread_priority.cpp
  net/tcp_device_source.cpp
  replay/replay_source.cpp
  serial/serial_source.cpp
  synth/synth_source.cpp
  usb/usb_source.cpp
)
# The network devices and their simulators, one folder each.
include(${CMAKE_CURRENT_LIST_DIR}/cs5/sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/rtc3d/sources.cmake OPTIONAL)
