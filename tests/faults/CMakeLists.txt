# Fault injection on the live path (issue 8): the fake device -> a relay that injects the fault
# -> PTY -> `emalive serve` with recording -> WebSocket clients (link_faults.py, one ctest per
# scenario), and the USB source unplugged and replugged under umockdev inside a running daemon.
# Rows for docs/reliability.md go to $EMALIVE_RELIABILITY_DIR/faults.tsv when that is set.
if(EXISTS /usr/bin/python3)
  foreach(scenario replug stall corrupt kill9 slow diskfull health)
    add_test(NAME faults.${scenario}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/link_faults.py $<TARGET_FILE:emalive> ${scenario})
    set_tests_properties(faults.${scenario} PROPERTIES TIMEOUT 90 SKIP_RETURN_CODE 77 LABELS faults)
  endforeach()
endif()

# The USB source unplugged and replugged under umockdev inside a running daemon (in-process).
if(TARGET PkgConfig::UMOCKDEV)
  emalive_add_test(faults_usb_replug_test SOURCES usb_replug_test.cpp
                   ${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan_off_umockdev.cpp
                   LIBS emalive_daemon PkgConfig::UMOCKDEV nlohmann_json::nlohmann_json LABELS threaded)
  target_link_options(faults_usb_replug_test PRIVATE -Wl,--no-as-needed -lumockdev-preload -Wl,--as-needed)
endif()

# The recorder hitting a write error (a file size limit standing in for a full disk).
emalive_add_test(faults_recorder_write_error_test SOURCES recorder_write_error_test.cpp LIBS emalive_pipeline emalive_protocol LABELS threaded)
