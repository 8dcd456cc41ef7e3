target_sources(emalive_core PRIVATE
  sim/prng.cpp
  sim/sensor_layout.cpp
  sim/sensor_layout_json.cpp
  sim/speech_motion.cpp
  sim/head_drift.cpp
  sim/vocal_tract.cpp
  sim/amplitude_synth.cpp
  sim/session_simulator.cpp
)
# The layout JSON code (sensor_layout_json.cpp only) uses nlohmann-json, header-only; the numeric
# core stays Eigen-only and no nlohmann header leaks through the core's headers.
target_link_libraries(emalive_core PRIVATE nlohmann_json::nlohmann_json)
# Where `--layout NAME` finds config/layouts/NAME.json in the source tree this binary was built
# from (the built-in layouts are embedded as well, so the binary works anywhere).
target_compile_definitions(emalive_core PRIVATE EMALIVE_LAYOUT_DIR="${PROJECT_SOURCE_DIR}/config/layouts")
