# Tests of drivers/ (emalive_add_test calls), of the device link codec, the pipeline and the
# record / fake-device commands.
emalive_add_test(link_codec_test SOURCES link_decoder_test.cpp LIBS emalive_protocol)
emalive_add_test(drivers_test
  SOURCES source_uri_test.cpp replay_source_test.cpp synth_source_test.cpp serial_source_test.cpp
  LIBS emalive_drivers util LABELS threaded)
emalive_add_test(pipeline_test SOURCES frame_queue_test.cpp recorder_test.cpp recorder_poses_test.cpp LIBS emalive_pipeline LABELS threaded)
# USB under umockdev: libumockdev-preload linked in (--no-as-needed) as libusb's tests do, so no
# wrapper is needed.
if(TARGET PkgConfig::UMOCKDEV)
  emalive_add_test(usb_source_test SOURCES usb_source_test.cpp ${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan_off_umockdev.cpp LIBS emalive_drivers PkgConfig::UMOCKDEV LABELS threaded)
  target_link_options(usb_source_test PRIVATE -Wl,--no-as-needed -lumockdev-preload -Wl,--as-needed)
else()
  message(STATUS "umockdev-1.0 not found: the USB source tests are not built")
endif()
# End-to-end tests through the `emalive` binary (fake-device, record).
emalive_add_test(record_cli_test SOURCES record_cli_test.cpp LIBS emalive_protocol nlohmann_json::nlohmann_json LABELS threaded)
add_dependencies(record_cli_test emalive)
# The network devices (cs5, RTC3D): protocol codecs, clients against the fake devices over loopback.
include(${CMAKE_CURRENT_SOURCE_DIR}/cs5.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/rtc3d.cmake OPTIONAL)
