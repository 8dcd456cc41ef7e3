target_sources(emalive_cli_lib PRIVATE
  cli_support.cpp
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
  cmd_serve.cpp
  cmd_animate.cpp
  cmd_register.cpp
)
