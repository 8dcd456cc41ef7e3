target_sources(emalive_drivers PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_source.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_fake_device.cpp
)
