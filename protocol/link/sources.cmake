target_sources(emalive_protocol PRIVATE
  link/crc32.cpp
  link/link_encoder.cpp
  link/link_decoder.cpp
)
