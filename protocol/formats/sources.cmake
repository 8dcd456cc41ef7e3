# File formats of the field (docs/formats.md).
target_sources(emalive_protocol PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sweep_header.cpp
  ${CMAKE_CURRENT_LIST_DIR}/binary_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text_lines.cpp
  ${CMAKE_CURRENT_LIST_DIR}/format_detect.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ag50x_header.cpp
  ${CMAKE_CURRENT_LIST_DIR}/amp_stream.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sweep_random_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/frame_log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pos_stream.cpp
  ${CMAKE_CURRENT_LIST_DIR}/binary_pos.cpp
  ${CMAKE_CURRENT_LIST_DIR}/carstens_txt.cpp
  ${CMAKE_CURRENT_LIST_DIR}/est_track.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bvh_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bvh_reader.cpp
)
