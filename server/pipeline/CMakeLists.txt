# emalive_pipeline: what sits between frame sources and processing: the bounded frame queue and
# the recorder (used by `emalive record` and, later, by the server).
add_library(emalive_pipeline STATIC
  frame_queue.cpp
  recorder.cpp
  recording_files.cpp
  target_log.cpp
)
target_include_directories(emalive_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_pipeline PUBLIC emalive_protocol emalive_drivers nlohmann_json::nlohmann_json Threads::Threads)
