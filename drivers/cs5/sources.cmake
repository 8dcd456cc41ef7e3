# Carstens cs5recorder: the network source (client) and the fake device (server) with its
# played-sample store.
target_sources(emalive_drivers PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/cs5_source.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cs5_sample_store.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cs5_fake_device.cpp
)
