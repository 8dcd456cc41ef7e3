# RTC3D (NDI Wave real-time API): the pure codec, the client against the simulated device over
# loopback TCP, and the fake-device command.
emalive_add_test(rtc3d_codec_test
  SOURCES rtc3d/rtc3d_codec_test.cpp rtc3d/rtc3d_parameters_test.cpp
  LIBS emalive_protocol)
emalive_add_test(rtc3d_source_test
  SOURCES rtc3d/rtc3d_source_test.cpp rtc3d/rtc3d_fault_test.cpp rtc3d/rtc3d_fake_device_test.cpp
  LIBS emalive_drivers LABELS threaded)
emalive_add_test(rtc3d_cli_test SOURCES rtc3d/rtc3d_cli_test.cpp LIBS emalive_drivers LABELS threaded)
add_dependencies(rtc3d_cli_test emalive)
