# Fuzz target of the cs5 codec: replies, text replies and the client's byte stream
# (protocol/device/cs5_*). Corpus: corpus/fuzz_cs5_snapshot/ (one valid reply per layout).
emalive_add_fuzzer(fuzz_cs5_snapshot fuzz_cs5_snapshot.cpp LIBS emalive_protocol)
target_include_directories(fuzz_cs5_snapshot PRIVATE ${PROJECT_SOURCE_DIR})
