# Fuzz targets of the simulator / head-correction JSON parsers (include(sim.cmake OPTIONAL)).
emalive_add_fuzzer(fuzz_head_json fuzz_head_json.cpp LIBS emalive_core)
