target_sources(emalive_drivers PRIVATE
  clock.cpp
  open_source.cpp
  paced_source.cpp
  source_base.cpp
  source_uri.cpp
  replay/replay_source.cpp
  replay/sweep_file.cpp
  serial/serial_source.cpp
  synth/synth_source.cpp
  usb/usb_source.cpp
)
