# emalive_daemon: the live pipeline of `emalive serve` (source → queue → solve/head correction
# → hub), its configuration and the simulator glue for synth: sources.
add_library(emalive_daemon STATIC
  builtin_session.cpp
  daemon.cpp
  daemon_config.cpp
  health.cpp
  layout_files.cpp
  live_palate_stage.cpp
  rig_stage.cpp
  sim_generator.cpp
  wire_poses.cpp
  stages/solve_stage.cpp
  stages/device_pose_stage.cpp
  stages/head_stage.cpp
  data_folders.cpp
  stages/stage_pipeline.cpp
  stages/targets_stage.cpp
  template_player.cpp
)
target_include_directories(emalive_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_daemon PUBLIC emalive_hub emalive_pipeline emalive_rig_io emalive_core emalive_drivers emalive_protocol)
target_compile_definitions(emalive_daemon PRIVATE
  EMALIVE_VERSION="${PROJECT_VERSION}"
  EMALIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
