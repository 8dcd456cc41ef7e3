# RTC3D (NDI Wave real-time API): packets, data frames, parameters XML, commands. Pure code.
target_sources(emalive_protocol PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_packet.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_data_frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_poses.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_xml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_parameters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rtc3d_command.cpp
)
