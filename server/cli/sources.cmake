target_sources(emalive_cli_lib PRIVATE
  cli_support.cpp
  stop_signals.cpp
  cli_source.cpp
  cmd_simulate.cpp
  cmd_convert.cpp
  cmd_info.cpp
  convert_formats.cpp
  convert_info.cpp
  cmd_solve.cpp
  head_correct.cpp
  progress_bar.cpp
  cmd_biteplate.cpp
  cmd_palate.cpp
  cmd_record.cpp
  cmd_fake_device.cpp
  fake_device_poses.cpp
  cmd_serve.cpp
  cmd_animate.cpp
  cmd_register.cpp
  register_rig.cpp
  register_session.cpp
  cmd_targets_report.cpp
  targets_report.cpp
)
# `emalive animate`: session input, rig, output (docs/animate.md).
target_sources(emalive_cli_lib PRIVATE
  animate_session.cpp
  animate_rig.cpp
  animate_output.cpp)
target_link_libraries(emalive_cli_lib PUBLIC emalive_rig_io)
# emalive register: decimation (meshoptimizer) and rig files.
target_link_libraries(emalive_cli_lib PUBLIC emalive_decimate)
