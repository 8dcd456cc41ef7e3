# Carstens cs5recorder real-time protocol: reply layouts, the binary snapshot codec, the text
# replies and the client's byte-stream state machine. Pure code (no I/O, no threads).
target_sources(emalive_protocol PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/cs5_layout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cs5_snapshot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cs5_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cs5_client_stream.cpp
)
