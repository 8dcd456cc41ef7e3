# Stream fixtures for the browser viewer's decoder tests: messages written by the server-side
# encoders (protocol/messages, protocol/formats BVH) plus a manifest of the expected values.
# ctest writes them to <build>/tests/fixtures/stream/; web-client/scripts/test.sh (after ctest)
# decodes them with web-client/src/protocol/*.
add_executable(make_stream_fixtures
  make_stream_fixtures.cpp fixture_writer.cpp coils_cases.cpp mesh_cases.cpp bvh_cases.cpp
  message_cases.cpp)
target_include_directories(make_stream_fixtures PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(make_stream_fixtures PRIVATE emalive_protocol)
add_test(NAME stream_fixtures
  COMMAND make_stream_fixtures ${PROJECT_BINARY_DIR}/tests/fixtures/stream)
