# Tests of protocol/ (emalive_add_test calls).
emalive_add_test(formats_test
  SOURCES amp_stream_test.cpp pos_stream_test.cpp carstens_txt_test.cpp est_track_test.cpp bvh_test.cpp
  LIBS emalive_protocol)

# Stream fixtures for the viewer's decoder tests (messages from the server-side encoders).
add_subdirectory(stream_fixtures)
