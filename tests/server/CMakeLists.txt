# Tests of protocol/messages, server/hub and server/daemon (real sockets, a WebSocket++ client).
emalive_add_test(server_messages_test SOURCES messages_test.cpp LIBS emalive_protocol)
emalive_add_test(server_daemon_config_test SOURCES daemon_config_test.cpp LIBS emalive_daemon)
emalive_add_test(server_health_test SOURCES health_test.cpp LIBS emalive_daemon)
emalive_add_test(server_data_folders_test SOURCES data_folders_test.cpp LIBS emalive_daemon)
emalive_add_test(server_log_test SOURCES log_test.cpp LIBS emalive_log)
emalive_add_test(server_stage_pipeline_test SOURCES stage_pipeline_test.cpp LIBS emalive_daemon)
emalive_add_test(server_targets_stage_test SOURCES targets_stage_test.cpp LIBS emalive_daemon)
emalive_add_test(server_layouts_test SOURCES layouts_test.cpp LIBS emalive_daemon LABELS threaded)
emalive_add_test(server_rig_stage_test SOURCES rig_stage_test.cpp LIBS emalive_daemon LABELS threaded)
find_package(websocketpp REQUIRED)
emalive_add_test(server_hub_test SOURCES hub_test.cpp LIBS emalive_hub websocketpp::websocketpp emalive_asio LABELS threaded)

# The Python example against a live `emalive serve` (Debian's python3-websockets).
if(EXISTS /usr/bin/python3)
  add_test(NAME server.python_example_against_serve
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_python_example.sh
                   $<TARGET_FILE:emalive> ${PROJECT_SOURCE_DIR}/examples/coils_client.py)
  set_tests_properties(server.python_example_against_serve PROPERTIES LABELS threaded TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# The fake device over a PTY (with stalls) -> serve -> the Python client; recording complete.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.fake_device_pty_to_serve
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_fake_device.sh
                   $<TARGET_FILE:emalive> ${PROJECT_SOURCE_DIR}/examples/coils_client.py
                   "synth:seed=3&noise=0.0004")
  set_tests_properties(server.fake_device_pty_to_serve PROPERTIES LABELS threaded TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# Same file through `emalive serve` (autokal) and `emalive solve`: equal coil poses.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.serve_poses_equal_solve
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_equals_solve.sh
                   $<TARGET_FILE:emalive> ${PROJECT_SOURCE_DIR}/examples/coils_client.py
                   ${EMALIVE_SHARED_DATA_DIR}/ag500-tapadm-demo/0001.amp)
  set_tests_properties(server.serve_poses_equal_solve PROPERTIES LABELS threaded TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# A bite-plate head frame and a measured palate (biteplate, palate) configured into serve: the
# palate contour is what /api/mesh serves.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.serve_head_frame_and_palate
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_head_frame_palate.sh $<TARGET_FILE:emalive>)
  set_tests_properties(server.serve_head_frame_and_palate PROPERTIES LABELS threaded TIMEOUT 120)
endif()

# Faulty clients (never reading, resetting mid-frame, 400 connecting and leaving, garbage and
# oversized messages) and a device that stalls, all at once, against `emalive serve` fed by the
# fake device over a PTY: a well-behaved client keeps every frame and the recording is complete.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.client_faults_and_device_stalls
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_client_faults.py $<TARGET_FILE:emalive> --seconds 12)
  set_tests_properties(server.client_faults_and_device_stalls PROPERTIES LABELS threaded TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()

# A rig file (config/rigs/mngu0.json) configured into serve; a missing one is a named error.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.serve_loads_a_rig_file
           COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_rig_file.sh $<TARGET_FILE:emalive>
                   ${PROJECT_SOURCE_DIR}/config/rigs/mngu0.json)
  set_tests_properties(server.serve_loads_a_rig_file PROPERTIES LABELS threaded TIMEOUT 120)
endif()

# The network devices end to end: fake cs5recorder and fake Wave replaying the real AG501 sweep ->
# serve -> WebSocket (poses equal the sweep's, device labels, the rig moves); record a fake Wave,
# replay the recording through another, record again: the same frames.
if(EXISTS /usr/bin/python3)
  add_test(NAME server.network_devices
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_network_devices.py $<TARGET_FILE:emalive>
                   ${EMALIVE_SHARED_DATA_DIR}/ag501-greek/0021.pos)
  set_tests_properties(server.network_devices PROPERTIES LABELS threaded TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()

# Biofeedback targets over the protocol against serve on the built-in replay (recorder on):
# events equal the rules applied to the streamed coils, sequences, the log, targets-report,
# refused sets and the control token (docs/biofeedback.md).
if(EXISTS /usr/bin/python3)
  add_test(NAME server.targets
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_targets.py $<TARGET_FILE:emalive>)
  set_tests_properties(server.targets PROPERTIES LABELS threaded TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
