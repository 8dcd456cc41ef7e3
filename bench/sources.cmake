# emalive_add_bench(...) calls, one per benchmark
emalive_add_bench(bench_rig SOURCES bench_rig.cpp LIBS emalive_rig_io)
emalive_add_bench(bench_link_decode SOURCES bench_link_decode.cpp LIBS emalive_protocol emalive_drivers util)
emalive_add_bench(bench_solver SOURCES bench_solver.cpp LIBS emalive_core emalive_protocol)
target_compile_definitions(bench_solver PRIVATE EMALIVE_CLI="$<TARGET_FILE:emalive>")
add_dependencies(bench_solver emalive)
