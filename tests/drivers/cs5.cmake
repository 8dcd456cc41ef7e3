# Carstens cs5recorder: the pure codec (no threads), the client against the fake device and
# scripted peers over loopback TCP (threaded), and the fake-device command end to end.
set(cs5_dir ${CMAKE_CURRENT_SOURCE_DIR}/cs5)
emalive_add_test(cs5_codec_test
  SOURCES ${cs5_dir}/cs5_codec_test.cpp ${cs5_dir}/cs5_text_test.cpp
  LIBS emalive_protocol)
emalive_add_test(cs5_driver_test
  SOURCES ${cs5_dir}/cs5_source_test.cpp ${cs5_dir}/cs5_peer_test.cpp ${cs5_dir}/cs5_fake_device_test.cpp
  LIBS emalive_drivers LABELS threaded)
emalive_add_test(cs5_cli_test SOURCES ${cs5_dir}/cs5_cli_test.cpp LIBS emalive_drivers LABELS threaded)
add_dependencies(cs5_cli_test emalive)
