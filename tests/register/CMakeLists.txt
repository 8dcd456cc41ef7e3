# Registration of a speaker's scans (server/core/register, emalive register).
emalive_add_test(register_core_test SOURCES
  register_test_support.cpp robust_loss_test.cpp palate_registration_test.cpp mandible_placement_test.cpp
  LIBS emalive_rig_io LABELS numeric)
emalive_add_test(register_decimate_test SOURCES register_test_support.cpp decimate_test.cpp
  LIBS emalive_decimate)
# `emalive register`: the built binary end to end.
emalive_add_test(register_cli_test SOURCES register_test_support.cpp register_cli_test.cpp
  LIBS emalive_rig_io emalive_decimate)
add_dependencies(register_cli_test emalive)
