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
