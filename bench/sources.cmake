# emalive_add_bench(...) calls, one per benchmark
emalive_add_bench(bench_rig SOURCES bench_rig.cpp LIBS emalive_rig_io)
emalive_add_bench(bench_link_decode SOURCES bench_link_decode.cpp LIBS emalive_protocol emalive_drivers util)
emalive_add_bench(bench_solver SOURCES bench_solver.cpp LIBS emalive_core emalive_protocol)
target_compile_definitions(bench_solver PRIVATE EMALIVE_CLI="$<TARGET_FILE:emalive>")
add_dependencies(bench_solver emalive)
# The seed paper's rig evaluation on the real AG501 sweeps (plain main; docs/rig-evaluation.md).
emalive_add_bench(rig_eval_ag501 SOURCES rig_eval_ag501.cpp LIBS emalive_rig_io)
target_compile_definitions(rig_eval_ag501 PRIVATE EMALIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           EMALIVE_SHARED_DATA_DIR="${EMALIVE_SHARED_DATA_DIR}")
emalive_add_bench(bench_collision SOURCES bench_collision.cpp LIBS emalive_core)
# emalive register: decimation of big scans and the palate fit (docs/register.md).
emalive_add_bench(bench_register SOURCES bench_register.cpp ${PROJECT_SOURCE_DIR}/tests/register/register_test_support.cpp
  LIBS emalive_decimate)
# A cheap WebSocket load client for bench_devices.py (raw sockets and epoll: no library).
add_executable(ws_load_client ws_load_client.cpp)
emalive_add_bench(bench_targets SOURCES bench_targets.cpp LIBS emalive_daemon)
