# Fuzz target of the device-link decoder (protocol/link). Corpus: corpus/fuzz_link_decoder/.
emalive_add_fuzzer(fuzz_link_decoder fuzz_link_decoder.cpp LIBS emalive_protocol)
