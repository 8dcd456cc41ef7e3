# Head correction, bite plate and palate trace (files head_*, biteplate_*, palate_*).
include_guard(GLOBAL)
target_sources(emalive_core PRIVATE
  solve/head_kabsch.cpp
  solve/head_frame.cpp
  solve/head_tracker.cpp
  solve/head_frame_json.cpp
  solve/biteplate_frame.cpp
  solve/palate_contour.cpp
  solve/palate_json.cpp
)
# head_frame_json.cpp and palate_json.cpp use nlohmann-json (header-only, not in our headers).
target_link_libraries(emalive_core PRIVATE nlohmann_json::nlohmann_json)
