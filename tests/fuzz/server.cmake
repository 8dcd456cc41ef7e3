# Fuzz targets of protocol/messages and server/daemon (control messages, configuration).
emalive_add_fuzzer(fuzz_client_message fuzz_client_message.cpp LIBS emalive_protocol)
emalive_add_fuzzer(fuzz_daemon_config fuzz_daemon_config.cpp LIBS emalive_daemon)
emalive_add_fuzzer(fuzz_target_set fuzz_target_set.cpp LIBS emalive_core)
